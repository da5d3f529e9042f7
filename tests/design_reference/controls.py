#!/usr/bin/env python3
"""Negative controls for design_ref.py: each is the reference with one rule of DESIGN
broken on purpose, run on the scene that exercises that rule, and each must disagree
with the stage's own image of it. They show that the agreement the test asks for is not
a comparison too loose to fail.

usage: controls.py OURS_DIR   (OURS_DIR holds SCENE.STAGE.ppm, the stages' images)
Prints one line a control; exits 1 if any control agrees with the stage's image.
"""
import os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = open(os.path.join(HERE, 'design_ref.py')).read()

# (what is broken, scene, stage, text of design_ref.py, its broken replacement)
CONTROLS = [
    ('camera: θ spans the image edges, not the outer pixel centres', 's7_camera', 'a2',
     'sj*j/(S.W-1))), mul(Yv, -sk*k/(S.H-1))', 'sj*j/S.W)), mul(Yv, -sk*k/S.H)'),
    ('output: gamma 2.2 instead of the sRGB curve', 's1_sphere', 'a2',
     'v = 12.92*x if x <= 0.0031308 else 1.055*x**(1/2.4) - 0.055', 'v = x**(1/2.2)'),
    ('attenuation: c1 and c2 ignored', 's3_atten', 'a2',
     'att[0] + att[1]*dist + att[2]*dist*dist', 'att[0]'),
    ('specular kept where N·L ≤ 0', 's10_specguard', 'a2',
     '        if ndl <= 0:\n', '        if ndl <= 0 and False:\n'),
    ('a triangle seen from behind keeps its normal', 's6_backface', 'a2',
     'N = Ng if dot(Ng, d) < 0 else mul(Ng, -1.0)', 'N = Ng'),
    ('shadows ignored', 's2_shadow', 'a5',
     "    if stage == 'a2': return (1.0, 1.0, 1.0)", '    return (1.0, 1.0, 1.0)'),
    ('max_depth one more', 's4_mirror', 'a5', 'depth >= S.max_depth', 'depth > S.max_depth'),
    ('a miss at max_depth is black, not B', 's4b_mirror_depth1', 'a5',
     '        return S.B\n', '        return S.B if depth < S.max_depth else (0.0, 0.0, 0.0)\n'),
    ('min_weight: a weight equal to it cut too', 's9_minweight', 'a5',
     'if max(w) >= S.min_weight:', 'if max(w) > S.min_weight:'),
    ('min_weight ignored', 's9_minweight', 'a5', 'if max(w) >= S.min_weight:', 'if True:'),
    ('glass blocks shadow rays', 's5_glass', 'a6',
     "if stage == 'a6' and max(kt) > 0:", 'if False:'),
    ('glass dims a shadow ray by kt once, not at every crossing', 's5_glass', 'a6',
     'vis = [vis[i]*kt[i] for i in range(3)]', 'vis = list(kt)'),
    ('always entering (no outward-normal test)', 's8_prism', 'a6',
     'entering = dot(d, Ng) < 0', 'entering = True'),
    ('total internal reflection drops kt', 's8_prism', 'a6',
     'refl_w = [refl_w[i] + kt[i] for i in range(3)]', 'pass'),
    ('fresnel ignored', 's5f_glass_fresnel', 'a6', "if m['fresnel'] else 0.0", 'if False else 0.0'),
    ('absorption ignored', 's8f_prism_fresnel_absorb', 'a6',
     "if stage == 'a6' and dot(d, Ng) > 0 and max(ob.m['sigma']) > 0:", 'if False:'),
]


def ppm(path):
    """Width, height and the RGB bytes of a binary PPM (P6, maxval 255, no comments)."""
    data = open(path, 'rb').read()
    magic, w, h, maxval = data.split(maxsplit=4)[:4]
    assert magic == b'P6' and maxval == b'255', path
    w, h = int(w), int(h)
    return w, h, data[len(data) - 3 * w * h:]


def main():
    ours_dir = sys.argv[1]
    agreeing = 0
    for what, scene, stage, text, broken in CONTROLS:
        assert text in SOURCE, f'{what}: design_ref.py no longer has {text!r}'
        ref = {'__name__': 'control'}
        exec(compile(SOURCE.replace(text, broken), f'control: {what}', 'exec'), ref)
        s = ref['load'](os.path.join(HERE, 'scenes', scene + '.toml'))
        out = os.path.join(ours_dir, f'{scene}.{stage}.control.ppm')
        ref['write_ppm'](out, s, ref['render'](s, stage))
        (w, h, a), (_, _, b) = ppm(os.path.join(ours_dir, f'{scene}.{stage}.ppm')), ppm(out)
        off = sum(1 for p in range(w * h) if max(abs(a[3 * p + c] - b[3 * p + c]) for c in range(3)) > 1)
        agreeing += off == 0
        print(f'{what:62s} {scene}.{stage}: {off} of {w * h} pixels off by more than one level')
    sys.exit(1 if agreeing else 0)


if __name__ == '__main__':
    main()
