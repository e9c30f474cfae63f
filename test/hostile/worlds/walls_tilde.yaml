walls: ~
