frame_id: ''
