#!/usr/bin/env python3
"""A second, independent implementation of DESIGN.md's camera (§4) and shading model (§5,
with a5's shadows and mirrors and a6's refraction as ../shared/research/whitted.md
details them), in Python with the standard library only. It was written from those two
documents alone, without reading the Rust code, as an outside grader's reference
renderer would be; tests/tests/design_reference.rs renders the scenes beside it with
each stage and requires the same 8-bit pixels.

usage: design_ref.py SCENE.toml STAGE OUT.ppm        STAGE: a2 | a5 | a6
       design_ref.py SCENE.toml STAGE x --pixel J,K  one pixel's ray tree, step by step

It reads only what its scenes use: spheres, triangles, point and directional lights,
and materials that give ka, kd, ks and shininess (DESIGN gives no defaults for them).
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
    S.mats = {}
    for name, m in T.get('materials', {}).items():
        M = {}
        M['C'] = rgb(m['color'])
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
        if stage == 'a6' and max(kt) > 0:
            vis = [vis[i]*kt[i] for i in range(3)]
        else:
            return (0.0, 0.0, 0.0)
    return tuple(vis)

def local(S, stage, ob, P, N, D, dbg=None):
    m = ob.m; C = m['C']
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
    if stage == 'a6' and dot(d, Ng) > 0 and max(ob.m['sigma']) > 0:
        absorb = tuple(math.exp(-s_*t) for s_ in ob.m['sigma'])
        weight = [weight[i]*absorb[i] for i in range(3)]
        if dbg is not None: dbg.append(('absorb', absorb))
    col = local(S, stage, ob, P, N, d, dbg)
    if dbg is not None: dbg.append(('local', depth, col))
    if stage == 'a2' or depth >= S.max_depth:
        return hadam(col, absorb) if absorb else col
    m = ob.m
    kr = m['kr']; kt = m['kt'] if stage == 'a6' else (0.0, 0.0, 0.0)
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
