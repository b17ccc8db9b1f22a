# The MRPoS demo room (ops/make-demo-map.py): map_server format, trinary mode
image: demo-room-map.pgm
resolution: 0.05
origin: [-2.5, -3.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
