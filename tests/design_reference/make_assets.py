#!/usr/bin/env python3
"""Writes the small PNG textures and the OBJ quad of scenes/ (committed; this says how
they were made): python3 make_assets.py, from this folder."""
import random, sys, os
sys.argv = ['x']
import importlib.util
here = os.path.dirname(os.path.abspath(__file__)); os.chdir(here)
spec = importlib.util.spec_from_file_location('r', os.path.join(here, 'design_ref.py')); r = importlib.util.module_from_spec(spec); spec.loader.exec_module(r)
rnd = random.Random(7)
W, H = 8, 6
pix = [[(rnd.randrange(256), rnd.randrange(256), rnd.randrange(256)) for c in range(W)] for rr in range(H)]
pix[0][0] = (255, 0, 0); pix[0][W-1] = (0, 255, 0); pix[H-1][0] = (0, 0, 255)   # corners, to see orientation
r.png_write('scenes/rgb8x6.png', W, H, pix)
g = [[rnd.randrange(256) for c in range(5)] for rr in range(3)]
r.png_write('scenes/grey5x3.png', 5, 3, g, grey=True)
# check the reader on what the writer wrote
w, h, n, mx, rows = r.png_read('scenes/rgb8x6.png'); assert rows == [[tuple(p) for p in row] for row in pix]
w, h, n, mx, rows = r.png_read('scenes/grey5x3.png'); assert rows == [[(v,) for v in row] for row in g]
open('scenes/quad_uv.obj', 'w').write('''# a unit quad in the z=0 plane, uv not aligned with xy (rotated and scaled)
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt -0.3 0.1
vt 1.1 -0.2
vt 1.4 1.3
vt 0.0 1.0
f 1/1 2/2 3/3
f 1/1 3/3 4/4
''')
print('ok')
