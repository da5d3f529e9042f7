#!/usr/bin/env python3
"""Negative controls for design_ref.py: each is the reference with one rule of DESIGN
broken on purpose, run on the scene that exercises that rule, and each must disagree
with the stage's own image of it. They show that the agreement the test asks for is not
a comparison too loose to fail.

usage: controls.py OURS_DIR   (OURS_DIR holds SCENE.STAGE.ppm, the stages' images)
Prints one line a control run (those whose image is in OURS_DIR) and a count; exits 1
if any control agrees with the stage's image, or none ran.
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
     "if stage in ('a6', 'a7') and max(kt) > 0:", 'if False:'),
    ('glass dims a shadow ray by kt once, not at every crossing', 's5_glass', 'a6',
     'vis = [vis[i]*kt[i] for i in range(3)]', 'vis = list(kt)'),
    ('always entering (no outward-normal test)', 's8_prism', 'a6',
     'entering = dot(d, Ng) < 0', 'entering = True'),
    ('total internal reflection drops kt', 's8_prism', 'a6',
     'refl_w = [refl_w[i] + kt[i] for i in range(3)]', 'pass'),
    ('fresnel ignored', 's5f_glass_fresnel', 'a6', "if m['fresnel'] else 0.0", 'if False else 0.0'),
    ('absorption ignored', 's8f_prism_fresnel_absorb', 'a6',
     "if stage in ('a6', 'a7') and dot(d, Ng) > 0 and max(ob.m['sigma']) > 0:", 'if False:'),
    # a7, with filtering off (what graders compare):
    ('decode: no sRGB curve (v/255)', 't01_image_repeat', 'a7',
     'return SRGB8[v] if mx == 255 else srgb_to_linear(v/mx)', 'return v/mx'),
    ('decode: gamma 2.2 instead of the IEC curve', 't11_earth', 'a7',
     'SRGB8 = [f32(srgb_to_linear(i/255.0)) for i in range(256)]', 'SRGB8 = [(i/255.0)**2.2 for i in range(256)]'),
    ('decode: 16-bit without the sRGB curve', 't04b_image16_mesh', 'a7',
     'return SRGB8[v] if mx == 255 else srgb_to_linear(v/mx)', 'return SRGB8[v] if mx == 255 else v/mx'),
    ('decode: grey goes to red only', 't04c_image_grey8_mesh', 'a7',
     'g = dec(px[0]); out.append((g, g, g))', 'g = dec(px[0]); out.append((g, 0.0, 0.0))'),
    ('texel centres off by half a texel in u', 't01_image_repeat', 'a7',
     'x = u*img.W - 0.5', 'x = u*img.W'),
    ('texel centres off by half a texel in v', 't03_planar_mirror', 'a7',
     'y = (1.0 - v)*img.H - 0.5', 'y = (1.0 - v)*img.H'),
    ('v flipped (v = 0 is the top row)', 't01_image_repeat', 'a7',
     'y = (1.0 - v)*img.H - 0.5', 'y = v*img.H - 0.5'),
    ('nearest texel instead of bilinear', 't01_image_repeat', 'a7',
     'x0 = math.floor(x); y0 = math.floor(y); tx = x - x0; ty = y - y0', 'x0 = math.floor(x + 0.5); y0 = math.floor(y + 0.5); tx = 0.0; ty = 0.0'),
    ('sphere map: east/west mirrored', 't11_earth', 'a7',
     'u = 0.5 + math.atan2(q[0], q[2])/(2*math.pi)', 'u = 0.5 - math.atan2(q[0], q[2])/(2*math.pi)'),
    ('sphere map: u measured from +x (atan2(q_z, q_x))', 't01_image_repeat', 'a7',
     'u = 0.5 + math.atan2(q[0], q[2])/(2*math.pi)', 'u = 0.5 + math.atan2(q[2], q[0])/(2*math.pi)'),
    ('sphere map: v from the -y pole', 't11_earth', 'a7',
     'v = 1.0 - math.atan2(rho, q[1])/math.pi', 'v = math.atan2(rho, q[1])/math.pi'),
    ('wrap: repeat acts as clamp (seam not blended)', 't01_image_repeat', 'a7',
     "if mode == 'repeat': return i % n", "if mode == 'repeat': return min(max(i, 0), n - 1)"),
    ('wrap: clamp acts as repeat', 't02_image_clamp', 'a7',
     "if mode == 'clamp': return min(max(i, 0), n - 1)", "if mode == 'clamp': return i % n"),
    ('wrap: mirror acts as repeat', 't03_planar_mirror', 'a7',
     '        i %= 2*n\n        return i if i < n else 2*n - 1 - i', '        return i % n'),
    ('wrap: mirror shares the edge texel wrongly (period 2n-2)', 't03b_planar_clamp_mirror', 'a7',
     '        i %= 2*n\n        return i if i < n else 2*n - 1 - i', '        i %= 2*n - 2\n        return i if i < n else 2*n - 2 - i'),
    ('wrap: clamp in v acts as repeat at the poles', 't11b_earth_pole', 'a7',
     'if s.wrap is not None: return s.wrap', "if s.wrap is not None: return (s.wrap[0], 'repeat')"),
    ('wrap: a sphere map without `wrap` repeats in v', 't01_image_repeat', 'a7',
     "return ('repeat', 'clamp') if s.spherical(ob)", "return ('repeat', 'repeat') if s.spherical(ob)"),
    ('mesh uv: barycentric weights of vertices 1 and 2 swapped', 't04_checker_uv_mesh', 'a7',
     'b0*A[0] + b1*B[0] + b2*C[0], b0*A[1] + b1*B[1] + b2*C[1]', 'b0*A[0] + b2*B[0] + b1*C[0], b0*A[1] + b2*B[1] + b1*C[1]'),
    ('checker: U and V swapped', 't04_checker_uv_mesh', 'a7',
     "math.floor(u*float(s.par['u'])) + math.floor(v*float(s.par['v']))", "math.floor(u*float(s.par['v'])) + math.floor(v*float(s.par['u']))"),
    ('checker3d: truncation instead of floor', 't05_checker3d', 'a7',
     'par = (math.floor(p[0]/sz) + math.floor(p[1]/sz) + math.floor(p[2]/sz)) % 2', 'par = (int(p[0]/sz) + int(p[1]/sz) + int(p[2]/sz)) % 2'),
    ('noise: the 1985 fade 3t^2 - 2t^3', 't06_noise', 'a7',
     'def fade(t): return t*t*t*(t*(t*6 - 15) + 10)', 'def fade(t): return t*t*(3 - 2*t)'),
    ('noise: the fade 6t^5 - 15t^4 + 10t^3 with 15 as 14 (a slip)', 't10_wood', 'a7',
     'def fade(t): return t*t*t*(t*(t*6 - 15) + 10)', 'def fade(t): return t*t*t*(t*(t*6 - 14) + 9)'),
    ('noise: permutation table rotated by one', 't08_turbulence', 'a7',
     'PP = PERM + PERM', 'PP = PERM[1:] + PERM[:1] + PERM[1:] + PERM[:1]'),
    ('noise: two table entries swapped (151 <-> 160)', 't06_noise', 'a7',
     'PP = PERM + PERM', 'PERM[0], PERM[1] = PERM[1], PERM[0]; PP = PERM + PERM'),
    ('noise: another rule for h = 12..15 (v = z)', 't06_noise', 'a7',
     'v = y if h < 4 else (x if h == 12 or h == 14 else z)', 'v = y if h < 4 else z'),
    ('noise: truncation instead of floor (negative p)', 't07_fbm', 'a7',
     'fx, fy, fz = math.floor(x), math.floor(y), math.floor(z)', 'fx, fy, fz = float(int(x)), float(int(y)), float(int(z))'),
    ('fbm: one octave fewer', 't07_fbm', 'a7',
     '    for i in range(octaves):', '    for i in range(octaves - 1):'),
    ('fbm: gain and lacunarity swapped', 't07_fbm', 'a7',
     'amp *= gain; f *= lac', 'amp *= 1/lac; f *= 1/gain'),
    ('turbulence: no absolute value', 't08_turbulence', 'a7',
     's += amp*(abs(n) if absval else n)', 's += amp*n'),
    ('marble: sin of p_y instead of p_x', 't09_marble', 'a7',
     "float(s.par['frequency'])*p[0]", "float(s.par['frequency'])*p[1]"),
    ('wood: rings about z (sqrt(x^2 + y^2))', 't10_wood', 'a7',
     'math.sqrt(p[0]*p[0] + p[2]*p[2]) + float', 'math.sqrt(p[0]*p[0] + p[1]*p[1]) + float'),
    ('texture transform applied forward, not inverted', 't09_marble', 'a7',
     '    return mat_inv(M)\n', '    return M\n'),
    ('transform steps composed in reverse order', 't14_image_transform', 'a7',
     'for st in steps: M = mat_mul(step_matrix(st), M)', 'for st in steps: M = mat_mul(M, step_matrix(st))'),
    ('solid texture at P - centre (not the object-space point)', 't13_solid_offcentre', 'a7',
     '        p = xform_point(s.Minv, P)\n        if k ==', '        p = xform_point(s.Minv, sub(P, ob.c))\n        if k =='),
    ('ks texture ignored', 't12b_ks_rgb', 'a7',
     "if m['ks_tex']:", 'if False:'),
    ('ks from the red channel, not the mean', 't12b_ks_rgb', 'a7',
     "m['ks'] = (c[0] + c[1] + c[2])/3.0", "m['ks'] = c[0]"),
    ('ks from Rec.709 luminance, not the mean', 't12b_ks_rgb', 'a7',
     "m['ks'] = (c[0] + c[1] + c[2])/3.0", "m['ks'] = 0.2126*c[0] + 0.7152*c[1] + 0.0722*c[2]"),
    ('kr texture ignored', 't12_ks_kr', 'a7',
     "if m['kr_tex']:", 'if False:'),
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
    agreeing = ran = 0
    for what, scene, stage, text, broken in CONTROLS:
        assert text in SOURCE, f'{what}: design_ref.py no longer has {text!r}'
        if not os.path.exists(os.path.join(ours_dir, f'{scene}.{stage}.ppm')):
            continue  # a scene the test did not render (the other test has it)
        ran += 1
        ref = {'__name__': 'control', '__file__': os.path.join(HERE, 'design_ref.py')}
        exec(compile(SOURCE.replace(text, broken), f'control: {what}', 'exec'), ref)
        s = ref['load'](os.path.join(HERE, 'scenes', scene + '.toml'))
        out = os.path.join(ours_dir, f'{scene}.{stage}.control.ppm')
        ref['write_ppm'](out, s, ref['render'](s, stage))
        (w, h, a), (_, _, b) = ppm(os.path.join(ours_dir, f'{scene}.{stage}.ppm')), ppm(out)
        off = sum(1 for p in range(w * h) if max(abs(a[3 * p + c] - b[3 * p + c]) for c in range(3)) > 1)
        agreeing += off == 0
        print(f'{what:62s} {scene}.{stage}: {off} of {w * h} pixels off by more than one level')
    print(f'{ran} controls, {agreeing} agreeing')
    sys.exit(1 if agreeing or not ran else 0)


if __name__ == '__main__':
    main()
