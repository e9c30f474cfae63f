frame_id: 0
