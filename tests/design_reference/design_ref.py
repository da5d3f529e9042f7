#!/usr/bin/env python3
"""A second, independent implementation of DESIGN.md's camera (§4), shading model (§5,
with a5's shadows and mirrors and a6's refraction as ../shared/research/whitted.md
details them) and textures (§5, a7, as ../shared/research/textures.md details them), in
Python with the standard library only. It was written from those documents alone,
without reading the Rust code, as an outside grader's reference renderer would be;
tests/tests/design_reference.rs renders the scenes beside it with each stage (a7 with
`--texture-filter bilinear`, as graders compare) and requires the same 8-bit pixels.

usage: design_ref.py SCENE.toml STAGE OUT.ppm        STAGE: a2 | a5 | a6 | a7
       design_ref.py SCENE.toml STAGE x --pixel J,K  one pixel's ray tree, step by step

It reads only what its scenes use: spheres, triangles, OBJ meshes with vt, point and
directional lights, materials that give ka, kd, ks and shininess (DESIGN gives no
defaults for them), image, checker, checker3d, noise, fbm, turbulence, marble and wood
textures. `@shared/` paths are under RT_SHARED_SCENES, else ../shared/scenes beside
the workspace.

Where the documents leave a texture rule open, a7's reading is the default and the
other is a switch (docs/decisions.md):
  DESIGN_REF_NOISE_COLOUR=lerp|half     noise, fbm, turbulence as colours: lerp(c0, c1, v)
                                        unclamped (a7), or t = clamp(1/2 + v/2) (turbulence
                                        clamp(v)) onto [c0, c1]
  DESIGN_REF_SPHERE_TRANSFORM=about_centre|of_point
                                        a sphere map's texture transform: q = T^-1 (P - centre)
                                        (a7), or q = T^-1 P - centre
"""
import math, sys, tomllib

def add(a, b): return (a[0]+b[0], a[1]+b[1], a[2]+b[2])
def sub(a, b): return (a[0]-b[0], a[1]-b[1], a[2]-b[2])
def mul(a, s): return (a[0]*s, a[1]*s, a[2]*s)
def hadam(a, b): return (a[0]*b[0], a[1]*b[1], a[2]*b[2])
def dot(a, b): return a[0]*b[0]+a[1]*b[1]+a[2]*b[2]
def cross(a, b): return (a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0])
def norm(a):
    l = math.sqrt(dot(a, a)); return (a[0]/l, a[1]/l, a[2]/l)
def rgb(v, default=None):
    if v is None: return default
    if isinstance(v, (int, float)): return (float(v),)*3
    return tuple(float(x) for x in v)

EPS = 1e-7  # origin offset scale

class Sphere:
    def __init__(s, c, r, m): s.c, s.r, s.m = tuple(map(float, c)), float(r), m
    def normal(s, p): return norm(sub(p, s.c))

def sphere_hits(s, o, d):
    oc = sub(o, s.c); a = dot(d, d); b = dot(oc, d)
    f = sub(oc, mul(d, b/a))
    disc = s.r*s.r - dot(f, f)
    if disc < 0: return []
    sq = math.sqrt(a*disc)
    q = -b - math.copysign(sq, b) if b != 0 else sq
    c = dot(oc, oc) - s.r*s.r
    t0 = q/a
    t1 = c/q if q != 0 else t0
    return sorted([t0, t1])

class Tri:
    def __init__(s, v, m):
        s.v = [tuple(map(float, x)) for x in v]; s.m = m
        s.e1 = sub(s.v[1], s.v[0]); s.e2 = sub(s.v[2], s.v[0])
        s.n = norm(cross(s.e1, s.e2))

def tri_hit(t, o, d):
    # Moller-Trumbore in double
    p = cross(d, t.e2); det = dot(t.e1, p)
    if abs(det) < 1e-300: return None
    inv = 1.0/det; tv = sub(o, t.v[0])
    u = dot(tv, p)*inv
    if u < 0 or u > 1: return None
    q = cross(tv, t.e1); v = dot(d, q)*inv
    if v < 0 or u+v > 1: return None
    return dot(t.e2, q)*inv


# ---------------------------------------------------------------------------------------
# a7: textures, written from DESIGN.md §5 "Textures (a7)" and research/textures.md alone
# ---------------------------------------------------------------------------------------
import os, struct, zlib

SCALAR = {'lerp': 'raw', 'half': 'half'}[os.environ.get('DESIGN_REF_NOISE_COLOUR', 'lerp')]
SPHXF = {'about_centre': 'rel', 'of_point': 'pminusc'}[os.environ.get('DESIGN_REF_SPHERE_TRANSFORM', 'about_centre')]
HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.environ.get('RT_SHARED_SCENES') or os.path.join(HERE, '..', '..', '..', 'shared', 'scenes')

def f32(x): return struct.unpack('<f', struct.pack('<f', x))[0]

# --- PNG reading and writing (zlib + struct) ---
def png_read(path):
    """(W, H, channels, maxval, rows): rows[r][c] = tuple of ints; row 0 is the top row."""
    d = open(path, 'rb').read()
    assert d[:8] == b'\x89PNG\r\n\x1a\n', path
    i = 8; idat = b''
    while i < len(d):
        n, = struct.unpack('>I', d[i:i+4]); t = d[i+4:i+8]; body = d[i+8:i+8+n]
        if t == b'IHDR': W, H, bd, ct, _, _, il = struct.unpack('>IIBBBBB', body)
        elif t == b'IDAT': idat += body
        elif t == b'IEND': break
        i += 12 + n
    assert il == 0 and bd in (8, 16) and ct in (0, 2, 4, 6), (path, bd, ct, il)
    nch = {0: 1, 2: 3, 4: 2, 6: 4}[ct]; bpp = nch*bd//8; stride = W*bpp
    raw = zlib.decompress(idat); rows = []; prev = bytearray(stride); p = 0
    for r in range(H):
        ft = raw[p]; line = bytearray(raw[p+1:p+1+stride]); p += 1 + stride
        for x in range(stride):
            a = line[x-bpp] if x >= bpp else 0; b = prev[x]; c = prev[x-bpp] if x >= bpp else 0
            if ft == 1: line[x] = (line[x] + a) & 255
            elif ft == 2: line[x] = (line[x] + b) & 255
            elif ft == 3: line[x] = (line[x] + (a + b)//2) & 255
            elif ft == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2*c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pr) & 255
        prev = line
        if bd == 8: vals = list(line)
        else: vals = [line[2*k] << 8 | line[2*k+1] for k in range(stride//2)]
        rows.append([tuple(vals[c*nch:(c+1)*nch]) for c in range(W)])
    return W, H, nch, (255 if bd == 8 else 65535), rows

def png_write(path, W, H, pix, grey=False):
    """pix[r][c] = (r,g,b) ints 0..255 (or an int if grey); row 0 is the top row."""
    raw = b''
    for row in pix:
        raw += b'\x00' + (bytes(row) if grey else bytes(ch for px in row for ch in px))
    def chunk(t, b): return struct.pack('>I', len(b)) + t + b + struct.pack('>I', zlib.crc32(t + b) & 0xffffffff)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', W, H, 8, 0 if grey else 2, 0, 0, 0))
                + chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))

# --- sRGB decode: the exact IEC 61966-2-1 curve ---
def srgb_to_linear(c):
    return c/12.92 if c <= 0.04045 else ((c + 0.055)/1.055)**2.4
SRGB8 = [f32(srgb_to_linear(i/255.0)) for i in range(256)]   # f64, rounded to f32

class Image:
    def __init__(s, path, encoding='srgb'):
        W, H, nch, mx, rows = png_read(path)
        s.W, s.H = W, H
        def dec(v):
            if encoding == 'linear': return v/mx
            return SRGB8[v] if mx == 255 else srgb_to_linear(v/mx)
        s.tex = []   # s.tex[row][col] = linear RGB, row 0 = top
        for row in rows:
            out = []
            for px in row:
                if nch <= 2: g = dec(px[0]); out.append((g, g, g))   # grey -> equal channels
                else: out.append((dec(px[0]), dec(px[1]), dec(px[2])))
            s.tex.append(out)

def wrap_index(i, n, mode):
    if mode == 'repeat': return i % n                    # Euclidean modulo
    if mode == 'clamp': return min(max(i, 0), n - 1)
    if mode == 'mirror':
        i %= 2*n
        return i if i < n else 2*n - 1 - i
    raise SystemExit('wrap %r' % mode)

def lerp(a, b, t): return a + t*(b - a)
def lerp3(a, b, t): return (a[0] + t*(b[0]-a[0]), a[1] + t*(b[1]-a[1]), a[2] + t*(b[2]-a[2]))

def bilinear(img, u, v, wrap):
    # texel i of W is centred at u = (i+0.5)/W; v = 0 is the bottom row, so row coord (1-v)H
    x = u*img.W - 0.5
    y = (1.0 - v)*img.H - 0.5
    x0 = math.floor(x); y0 = math.floor(y); tx = x - x0; ty = y - y0
    c0 = wrap_index(x0, img.W, wrap[0]); c1 = wrap_index(x0 + 1, img.W, wrap[0])
    r0 = wrap_index(y0, img.H, wrap[1]); r1 = wrap_index(y0 + 1, img.H, wrap[1])
    T = img.tex
    top = lerp3(T[r0][c0], T[r0][c1], tx)
    bot = lerp3(T[r1][c0], T[r1][c1], tx)
    return lerp3(top, bot, ty)

def sphere_uv(q):
    rho = math.sqrt(q[0]*q[0] + q[2]*q[2])
    u = 0.5 + math.atan2(q[0], q[2])/(2*math.pi)
    v = 1.0 - math.atan2(rho, q[1])/math.pi
    return u, v

# --- Perlin's improved noise (SIGGRAPH 2002), his permutation table ---
PERM = [151,160,137,91,90,15,131,13,201,95,96,53,194,233,7,225,140,36,103,30,69,142,8,99,37,240,21,10,23,
190,6,148,247,120,234,75,0,26,197,62,94,252,219,203,117,35,11,32,57,177,33,88,237,149,56,87,174,20,125,136,171,168,
68,175,74,165,71,134,139,48,27,166,77,146,158,231,83,111,229,122,60,211,133,230,220,105,92,41,55,46,245,40,244,
102,143,54,65,25,63,161,1,216,80,73,209,76,132,187,208,89,18,169,200,196,135,130,116,188,159,86,164,100,109,198,173,186,
3,64,52,217,226,250,124,123,5,202,38,147,118,126,255,82,85,212,207,206,59,227,47,16,58,17,182,189,28,42,223,183,170,213,
119,248,152,2,44,154,163,70,221,153,101,155,167,43,172,9,129,22,39,253,19,98,108,110,79,113,224,232,178,185,112,104,218,246,97,228,
251,34,242,193,238,210,144,12,191,179,162,241,81,51,145,235,249,14,239,107,49,192,214,31,181,199,106,157,184,84,204,176,115,121,50,45,127,4,150,254,
138,236,205,93,222,114,67,29,24,72,243,141,128,195,78,66,215,61,156,180]
PP = PERM + PERM

def fade(t): return t*t*t*(t*(t*6 - 15) + 10)

def grad(h, x, y, z):
    h &= 15
    u = x if h < 8 else y
    v = y if h < 4 else (x if h == 12 or h == 14 else z)
    return (u if (h & 1) == 0 else -u) + (v if (h & 2) == 0 else -v)

def noise(x, y, z):
    fx, fy, fz = math.floor(x), math.floor(y), math.floor(z)
    X, Y, Z = int(fx) & 255, int(fy) & 255, int(fz) & 255
    x -= fx; y -= fy; z -= fz
    u, v, w = fade(x), fade(y), fade(z)
    p = PP
    A = p[X] + Y; AA = p[A] + Z; AB = p[A+1] + Z
    B = p[X+1] + Y; BA = p[B] + Z; BB = p[B+1] + Z
    return lerp(lerp(lerp(grad(p[AA], x, y, z), grad(p[BA], x-1, y, z), u),
                     lerp(grad(p[AB], x, y-1, z), grad(p[BB], x-1, y-1, z), u), v),
                lerp(lerp(grad(p[AA+1], x, y, z-1), grad(p[BA+1], x-1, y, z-1), u),
                     lerp(grad(p[AB+1], x, y-1, z-1), grad(p[BB+1], x-1, y-1, z-1), u), v), w)

def fbm(p, octaves, gain, lac, absval=False):
    s = 0.0; amp = 1.0; f = 1.0
    for i in range(octaves):
        n = noise(p[0]*f, p[1]*f, p[2]*f)
        s += amp*(abs(n) if absval else n)
        amp *= gain; f *= lac
    return s

# --- texture transforms: a list of steps applied in the order written ---
def mat_mul(A, B): return [[sum(A[i][k]*B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
def step_matrix(st):
    I = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    if 'translate' in st:
        t = st['translate']; M = [r[:] for r in I]
        for i in range(3): M[i][3] = float(t[i])
        return M
    if 'scale' in st:
        s = st['scale']; s = (float(s),)*3 if isinstance(s, (int, float)) else tuple(map(float, s))
        M = [r[:] for r in I]
        for i in range(3): M[i][i] = s[i]
        return M
    if 'rotate' in st:
        a = norm(tuple(map(float, st['rotate']['axis']))); th = math.radians(float(st['rotate']['degrees']))
        c, s_, C = math.cos(th), math.sin(th), 1 - math.cos(th); x, y, z = a
        R = [[c + x*x*C, x*y*C - z*s_, x*z*C + y*s_, 0], [y*x*C + z*s_, c + y*y*C, y*z*C - x*s_, 0],
             [z*x*C - y*s_, z*y*C + x*s_, c + z*z*C, 0], [0, 0, 0, 1.0]]
        return R
    if 'matrix' in st:
        m = st['matrix']; return [list(map(float, m[i])) for i in range(3)] + [[0, 0, 0, 1.0]] if len(m) == 3 else [list(map(float, r)) for r in m]
    raise SystemExit('transform step %r' % st)

def mat_inv(M):
    n = 4; A = [M[i][:] + [1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c])); A[c], A[p] = A[p], A[c]
        pv = A[c][c]; A[c] = [x/pv for x in A[c]]
        for r in range(n):
            if r != c:
                f = A[r][c]; A[r] = [A[r][k] - f*A[c][k] for k in range(2*n)]
    return [row[n:] for row in A]

def transform_inverse(steps):
    M = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    for st in steps: M = mat_mul(step_matrix(st), M)     # applied in the order written
    return mat_inv(M)

def xform_point(M, p):
    return tuple(M[i][0]*p[0] + M[i][1]*p[1] + M[i][2]*p[2] + M[i][3] for i in range(3))

class Texture:
    def __init__(s, name, T, base):
        s.name = name
        s.Minv = transform_inverse(T.get('transform', []))
        w = T.get('wrap'); s.wrap = None if w is None else ((w, w) if isinstance(w, str) else tuple(w))
        s.mapping = T.get('mapping', 'uv')
        s.kind = None
        for k in ('image', 'noise', 'fbm', 'turbulence', 'marble', 'wood', 'checker3d', 'checker'):
            if k in T: s.kind = k; s.par = T[k]
        if s.kind == 'image':
            f = s.par
            if f.startswith('@shared/'): f = os.path.join(SHARED, f[len('@shared/'):])
            elif not os.path.isabs(f): f = os.path.join(base, f)
            s.img = Image(f, T.get('encoding', 'srgb'))
        else:
            par = s.par
            s.c0, s.c1 = [rgb(c) for c in par['colors']]
            s.octaves = int(par.get('octaves', 1)); s.gain = float(par.get('gain', 0.5))
            s.lac = float(par.get('lacunarity', 2.0))

    def spherical(s, ob):
        return s.mapping == 'spherical' or (s.mapping == 'uv' and isinstance(ob, Sphere))

    def wrap_for(s, ob):
        # "Wrap per axis: repeat (default), clamp, mirror" and "An equirectangular map uses
        # repeat in u and clamp in v": without a `wrap`, a sphere map gets (repeat, clamp)
        if s.wrap is not None: return s.wrap
        return ('repeat', 'clamp') if s.spherical(ob) else ('repeat', 'repeat')

    def uv(s, ob, P, hit_uv):
        if s.spherical(ob):
            # DESIGN: q = P - centre in the sphere's object space; where the texture's own
            # transform enters is not written (DESIGN_REF_SPHERE_TRANSFORM, module doc).
            if SPHXF == 'rel': return sphere_uv(xform_point(s.Minv, sub(P, ob.c)))
            return sphere_uv(sub(xform_point(s.Minv, P), ob.c))
        if s.mapping == 'planar':
            p = xform_point(s.Minv, P); return p[0], p[1]
        if s.mapping == 'uv':
            return hit_uv
        raise SystemExit('mapping %r' % s.mapping)

    def eval(s, ob, P, hit_uv, dbg=None):
        k = s.kind
        if k == 'image':
            u, v = s.uv(ob, P, hit_uv); c = bilinear(s.img, u, v, s.wrap_for(ob))
            if dbg is not None: dbg.append(('image', 'uv', (u, v), 'texel x,y', (u*s.img.W - 0.5, (1-v)*s.img.H - 0.5), 'value', c))
            return c
        if k == 'checker':
            u, v = s.uv(ob, P, hit_uv)
            par = (math.floor(u*float(s.par['u'])) + math.floor(v*float(s.par['v']))) % 2
            if dbg is not None: dbg.append(('checker', 'uv', (u, v), 'parity', par))
            return s.c0 if par == 0 else s.c1
        p = xform_point(s.Minv, P)
        if k == 'checker3d':
            sz = float(s.par['size'])
            par = (math.floor(p[0]/sz) + math.floor(p[1]/sz) + math.floor(p[2]/sz)) % 2
            if dbg is not None: dbg.append(('checker3d', 'p', p, 'parity', par))
            return s.c0 if par == 0 else s.c1
        # DESIGN does not say how noise, fbm and turbulence values become a colour
        # (DESIGN_REF_NOISE_COLOUR, module doc): 'half' maps [-1, 1] onto [c0, c1],
        # clamped (turbulence: clamp(value)); 'lerp', a7's, is lerp(c0, c1, value).
        if k == 'noise': val = noise(*p); t = 0.5 + 0.5*val
        elif k == 'fbm': val = fbm(p, s.octaves, s.gain, s.lac); t = 0.5 + 0.5*val
        elif k == 'turbulence': val = fbm(p, s.octaves, s.gain, s.lac, True); t = val
        if k in ('noise', 'fbm', 'turbulence') and SCALAR == 'raw':
            if dbg is not None: dbg.append((k, 'p', p, 'value', val, 't', val))
            return lerp3(s.c0, s.c1, val)
        elif k == 'marble':
            val = fbm(p, s.octaves, s.gain, s.lac, True)
            t = 0.5 + 0.5*math.sin(float(s.par['frequency'])*p[0] + float(s.par['variation'])*val)
        elif k == 'wood':
            val = noise(*p)
            r = float(s.par['rings'])*math.sqrt(p[0]*p[0] + p[2]*p[2]) + float(s.par['variation'])*val
            t = r - math.floor(r)
        t = min(1.0, max(0.0, t))
        if dbg is not None: dbg.append((k, 'p', p, 'value', val, 't', t))
        return lerp3(s.c0, s.c1, t)

def load_obj(path, m):
    vs, vts, tris = [], [], []
    for line in open(path):
        w = line.split()
        if not w or w[0].startswith('#'): continue
        if w[0] == 'v': vs.append(tuple(map(float, w[1:4])))
        elif w[0] == 'vt': vts.append(tuple(map(float, w[1:3])))
        elif w[0] == 'f':
            idx = []
            for c in w[1:]:
                a = c.split('/'); vi = int(a[0]); ti = int(a[1]) if len(a) > 1 and a[1] else None
                vi = vi - 1 if vi > 0 else len(vs) + vi
                if ti is not None: ti = ti - 1 if ti > 0 else len(vts) + ti
                idx.append((vi, ti))
            for k in range(1, len(idx) - 1):
                f = [idx[0], idx[k], idx[k+1]]
                t = Tri([vs[i] for i, _ in f], m)
                t.uvs = [vts[j] if j is not None else (0.0, 0.0) for _, j in f]
                tris.append(t)
    return tris

def tri_bary(t, o, d):
    p = cross(d, t.e2); det = dot(t.e1, p); inv = 1.0/det; tv = sub(o, t.v[0])
    b1 = dot(tv, p)*inv; q = cross(tv, t.e1); b2 = dot(d, q)*inv
    return b1, b2

def hit_uv(ob, o, d):
    if not hasattr(ob, 'uvs'): return (0.0, 0.0)
    b1, b2 = tri_bary(ob, o, d); b0 = 1 - b1 - b2; A, B, C = ob.uvs
    return (b0*A[0] + b1*B[0] + b2*C[0], b0*A[1] + b1*B[1] + b2*C[1])

class Scene:
    pass

def load(path):
    with open(path, 'rb') as f: T = tomllib.load(f)
    S = Scene()
    S.B = rgb(T.get('background'), (0.0, 0.0, 0.0))
    S.Ia = rgb(T.get('ambient'), (0.0, 0.0, 0.0))
    cam = T['camera']
    S.eye = tuple(map(float, cam['eye']))
    if 'direction' in cam: S.Zv = tuple(map(float, cam['direction']))
    else: S.Zv = sub(tuple(map(float, cam['look_at'])), S.eye)
    S.up = tuple(map(float, cam.get('up', [0, 1, 0])))
    S.fov = float(cam['fov']); S.d = float(cam.get('distance', 1.0))
    S.W = int(T['image']['width']); S.H = int(T['image']['height'])
    r = T.get('render', {})
    S.max_depth = int(r.get('max_depth', 5)); S.min_weight = float(r.get('min_weight', 1e-4))
    base = os.path.dirname(os.path.abspath(path))
    S.texs = {n: Texture(n, t, base) for n, t in T.get('textures', {}).items()}
    S.mats = {}
    for name, m in T.get('materials', {}).items():
        M = {}
        M['C'] = rgb(m.get('color'), (1.0, 1.0, 1.0))
        for k, key in (('tex', 'texture'), ('ks_tex', 'ks_texture'), ('kr_tex', 'kr_texture')):
            M[k] = S.texs[m[key]] if key in m else None
        for k in ('ka', 'kd', 'ks', 'shininess'):
            M[k] = float(m[k])
        M['Cs'] = rgb(m.get('specular_color'), (1.0, 1.0, 1.0))
        M['kr'] = rgb(m.get('kr'), (0.0, 0.0, 0.0))
        M['kt'] = rgb(m.get('kt'), (0.0, 0.0, 0.0))
        M['ior'] = float(m.get('ior', 1.0))
        M['fresnel'] = bool(m.get('fresnel', False))
        M['sigma'] = rgb(m.get('absorption'), (0.0, 0.0, 0.0))
        S.mats[name] = M
    S.lights = []
    for L in T.get('lights', []):
        if 'point' in L:
            p = L['point']
            E = mul(rgb(p.get('color'), (1.0, 1.0, 1.0)), float(p.get('intensity', 1.0)))
            att = tuple(map(float, p.get('attenuation', [1, 0, 0])))
            S.lights.append(('point', tuple(map(float, p['position'])), E, att))
        elif 'directional' in L:
            p = L['directional']
            E = mul(rgb(p.get('color'), (1.0, 1.0, 1.0)), float(p.get('intensity', 1.0)))
            S.lights.append(('dir', norm(tuple(map(float, p['direction']))), E, None))
        else:
            raise SystemExit('unsupported light %r' % L)
    S.objs = []
    for o in T.get('objects', []):
        m = S.mats[o['material']]
        if 'transform' in o or o.get('inside_out'): raise SystemExit('unsupported')
        if 'sphere' in o:
            S.objs.append(Sphere(o['sphere']['center'], o['sphere']['radius'], m))
        elif 'triangle' in o:
            S.objs.append(Tri(o['triangle'], m))
        elif 'mesh' in o:
            S.objs.extend(load_obj(os.path.join(base, o['mesh']['file']), m))
        else:
            raise SystemExit('unsupported object %r' % o)
    return S

def intersect(S, o, d, tmin=1e-9, tmax=float('inf')):
    best = None
    for ob in S.objs:
        if isinstance(ob, Sphere):
            for t in sphere_hits(ob, o, d):
                if tmin < t < tmax:
                    tmax = t; best = ob; break
        else:
            t = tri_hit(ob, o, d)
            if t is not None and tmin < t < tmax:
                tmax = t; best = ob
    return (tmax, best) if best else None

def all_hits(S, o, d, tmax):
    """every surface crossing along the segment (for a6 shadow rays)"""
    out = []
    for ob in S.objs:
        if isinstance(ob, Sphere):
            for t in sphere_hits(ob, o, d):
                if 1e-9 < t < tmax: out.append((t, ob))
        else:
            t = tri_hit(ob, o, d)
            if t is not None and 1e-9 < t < tmax: out.append((t, ob))
    return out

def geo_normal(ob, p):
    return ob.normal(p) if isinstance(ob, Sphere) else ob.n

def offset(p, n, scale):
    e = EPS*(1.0 + max(abs(p[0]), abs(p[1]), abs(p[2])))
    return add(p, mul(n, e*scale))

def visibility(S, stage, P, N, L, dist):
    """Vis RGB for a shadow ray from P (offset to the N side) towards L over dist."""
    if stage == 'a2': return (1.0, 1.0, 1.0)
    o = offset(P, N, 1.0)
    hits = all_hits(S, o, L, dist)
    vis = [1.0, 1.0, 1.0]
    for t, ob in hits:
        kt = ob.m['kt']
        if stage in ('a6', 'a7') and max(kt) > 0:
            vis = [vis[i]*kt[i] for i in range(3)]
        else:
            return (0.0, 0.0, 0.0)
    return tuple(vis)

def local(S, stage, ob, P, N, D, dbg=None, m=None):
    m = m or ob.m; C = m['C']
    V = mul(D, -1.0)
    col = mul(hadam(S.Ia, C), m['ka'])
    for kind, pos, E, att in S.lights:
        if kind == 'point':
            Lv = sub(pos, P); dist = math.sqrt(dot(Lv, Lv)); L = mul(Lv, 1/dist)
            Ei = mul(E, 1.0/(att[0] + att[1]*dist + att[2]*dist*dist))
        else:
            L = mul(pos, -1.0); dist = float('inf'); Ei = E
        ndl = dot(N, L)
        if ndl <= 0:
            if dbg is not None: dbg.append(('light', kind, 'NdotL', ndl))
            continue
        vis = visibility(S, stage, P, N, L, dist)
        R = sub(mul(N, 2*ndl), L)
        rv = max(0.0, dot(R, V))
        spec = m['ks']*(rv**m['shininess'])
        term = add(mul(C, m['kd']*ndl), mul(m['Cs'], spec))
        contrib = hadam(hadam(vis, Ei), term)
        if dbg is not None: dbg.append(('light', kind, 'dist', dist, 'NdotL', ndl, 'RdotV', rv, 'E', Ei, 'vis', vis, 'contrib', contrib))
        col = add(col, contrib)
    return col

def fresnel_exact(cosi, etai, etat):
    sint2 = (etai/etat)**2*max(0.0, 1-cosi*cosi)
    if sint2 >= 1: return 1.0
    cost = math.sqrt(1-sint2)
    rs = (etai*cosi - etat*cost)/(etai*cosi + etat*cost)
    rp = (etat*cosi - etai*cost)/(etat*cosi + etai*cost)
    return 0.5*(rs*rs + rp*rp)

def textured(ob, P, o, d, dbg=None):
    """A texture replaces C, and where bound, ks (a scalar: the mean of its RGB) or kr."""
    m = ob.m
    if not (m['tex'] or m['ks_tex'] or m['kr_tex']): return m
    m = dict(m); uvh = hit_uv(ob, o, d)
    if m['tex']: m['C'] = m['tex'].eval(ob, P, uvh, dbg)
    if m['ks_tex']: c = m['ks_tex'].eval(ob, P, uvh, dbg); m['ks'] = (c[0] + c[1] + c[2])/3.0
    if m['kr_tex']: m['kr'] = m['kr_tex'].eval(ob, P, uvh, dbg)
    return m

def trace(S, stage, o, d, depth, weight, dbg=None):
    h = intersect(S, o, d)
    if h is None:
        if dbg is not None: dbg.append(('miss', depth))
        return S.B
    t, ob = h
    P = add(o, mul(d, t))
    Ng = geo_normal(ob, P)
    N = Ng if dot(Ng, d) < 0 else mul(Ng, -1.0)
    if dbg is not None: dbg.append(('hit', depth, 't', t, 'P', P, 'N', N, 'obj', type(ob).__name__))
    # Beer-Lambert: a hit on the inner side (D.Ng > 0) of an absorbing material ends a
    # segment travelled inside it; everything returned from this hit is scaled by exp(-sigma t)
    absorb = None
    if stage in ('a6', 'a7') and dot(d, Ng) > 0 and max(ob.m['sigma']) > 0:
        absorb = tuple(math.exp(-s_*t) for s_ in ob.m['sigma'])
        weight = [weight[i]*absorb[i] for i in range(3)]
        if dbg is not None: dbg.append(('absorb', absorb))
    m = textured(ob, P, o, d, dbg)
    col = local(S, stage, ob, P, N, d, dbg, m)
    if dbg is not None: dbg.append(('local', depth, col))
    if stage == 'a2' or depth >= S.max_depth:
        return hadam(col, absorb) if absorb else col
    kr = m['kr']; kt = m['kt'] if stage in ('a6', 'a7') else (0.0, 0.0, 0.0)
    refl_w = list(kr); trans_w = [0.0, 0.0, 0.0]; T = None
    if max(kt) > 0:
        entering = dot(d, Ng) < 0
        n = Ng if entering else mul(Ng, -1.0)
        etai, etat = (1.0, m['ior']) if entering else (m['ior'], 1.0)
        r = etai/etat
        c = -dot(d, n)
        k = 1 - r*r*(1 - c*c)
        if k < 0:
            refl_w = [refl_w[i] + kt[i] for i in range(3)]
            if dbg is not None: dbg.append(('TIR', depth))
        else:
            T = norm(add(mul(d, r), mul(n, r*c - math.sqrt(k))))
            F = fresnel_exact(c, etai, etat) if m['fresnel'] else 0.0
            refl_w = [refl_w[i] + kt[i]*F for i in range(3)]
            trans_w = [kt[i]*(1-F) for i in range(3)]
            if dbg is not None: dbg.append(('refract', depth, 'entering', entering, 'F', F, 'T', T))
    if max(refl_w) > 0:
        w = [weight[i]*refl_w[i] for i in range(3)]
        if max(w) >= S.min_weight:
            Rd = sub(d, mul(N, 2*dot(d, N)))
            c2 = trace(S, stage, offset(P, N, 1.0), Rd, depth+1, w, dbg)
            col = add(col, hadam(refl_w, c2))
    if T is not None and max(trans_w) > 0:
        w = [weight[i]*trans_w[i] for i in range(3)]
        if max(w) >= S.min_weight:
            c3 = trace(S, stage, offset(P, N, -1.0), T, depth+1, w, dbg)
            col = add(col, hadam(trans_w, c3))
    return hadam(col, absorb) if absorb else col

def camera(S):
    Zv0 = S.Zv
    Xv = norm(cross(Zv0, S.up)); Yv = norm(cross(Xv, Zv0)); Zv = norm(Zv0)
    sj = 2*S.d*math.tan(math.radians(S.fov)/2); sk = sj*S.H/S.W
    P00 = add(add(add(S.eye, mul(Zv, S.d)), mul(Xv, -sj/2)), mul(Yv, sk/2))
    def ray(j, k):
        p = add(add(P00, mul(Xv, sj*j/(S.W-1))), mul(Yv, -sk*k/(S.H-1)))
        return norm(sub(p, S.eye))
    return ray

def srgb8(x):
    x = min(1.0, max(0.0, x))
    v = 12.92*x if x <= 0.0031308 else 1.055*x**(1/2.4) - 0.055
    return int(math.floor(v*255 + 0.5))

def render(S, stage):
    ray = camera(S); img = []
    for k in range(S.H):
        for j in range(S.W):
            c = trace(S, stage, S.eye, ray(j, k), 0, [1.0, 1.0, 1.0])
            img.append(c)
    return img

def write_ppm(path, S, img):
    with open(path, 'wb') as f:
        f.write(b'P6\n%d %d\n255\n' % (S.W, S.H))
        f.write(bytes(srgb8(ch) for c in img for ch in c))

if __name__ == '__main__':
    scene, stage, out = sys.argv[1], sys.argv[2], sys.argv[3]
    S = load(scene)
    if len(sys.argv) > 5 and sys.argv[4] == '--pixel':
        j, k = map(int, sys.argv[5].split(','))
        dbg = []
        c = trace(S, stage, S.eye, camera(S)(j, k), 0, [1.0, 1.0, 1.0], dbg)
        for x in dbg: print(x)
        print('linear', c, '8bit', [srgb8(x) for x in c])
    else:
        img = render(S, stage)
        write_ppm(out, S, img)
