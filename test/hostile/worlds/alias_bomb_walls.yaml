a: &a [1]
walls: *a
