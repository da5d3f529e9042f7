"""The bunny with one point light and a diffuse material, 512², 1 spp at pixel
centres: Mitsuba 3's `direct` integrator (one shadow ray per hit) against a5.

Run by tests/benches/mitsuba.sh, which makes the virtual environment (mitsuba,
numpy), builds a5 and passes its path. Checks that the two images agree and prints
both render times at 1 and 2 threads (median of ROUNDS, interleaved).

Matching the two:
* camera: DESIGN §4's θ spans the centres of the outer pixel columns, Mitsuba's
  `fov` the film's edges, so tan(fov/2) = tan(θ/2)·W/(W−1);
* samples: Mitsuba's `stratified` sampler with one unjittered sample is the pixel
  centre, and the `box` filter keeps it in its pixel;
* shading: ours is kd·C·E·max(0, N·L) with E = I/d² (attenuation (0, 0, 1)), no
  ambient, no specular; Mitsuba's Lambertian BRDF is ρ/π, so ours = π·Mitsuba;
  both shade two-sided with flat (face) normals (`twosided` in Mitsuba);
* work: `direct` with emitter_samples = 1 and bsdf_samples = 0 casts one shadow
  ray per hit, as a5 does for one point light; both times exclude loading the
  scene and building the BVH (a5's `seconds_render`, Mitsuba's `mi.render`).
"""

import json
import math
import os
import statistics
import subprocess
import sys
import time

import drjit as dr
import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")

SIZE = 512
FOV = 45.0  # ours: θ between the centres of the outer columns


def bunny_bounds(path):
    vs = [list(map(float, line.split()[1:4])) for line in open(path) if line.startswith("v ")]
    a = np.array(vs, dtype=np.float64)
    return a.min(axis=0), a.max(axis=0)


def main():
    a5, mesh, out = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    rounds = int(os.environ.get("ROUNDS", "3"))
    os.makedirs(out, exist_ok=True)
    lo, hi = bunny_bounds(mesh)
    center, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    eye = center + np.array([0.0, 0.0, 2.5 * radius])
    light = center + np.array([1.0, 2.0, 1.5]) * 2.0 * radius
    intensity = float(np.sum((light - center) ** 2))  # E ≈ 1 at the model's centre
    albedo = 0.8
    f3 = lambda v: "[" + ", ".join(f"{x:.9g}" for x in v) + "]"
    toml = f"""# Written by tests/benches/mitsuba_compare.py: the scene both renderers draw.
background = [0, 0, 0]
ambient = [0, 0, 0]

[camera]
eye = {f3(eye)}
look_at = {f3(center)}
up = [0, 1, 0]
fov = {FOV}

[image]
width = {SIZE}
height = {SIZE}

[materials.diffuse]
color = [{albedo}, {albedo}, {albedo}]
ka = 0
kd = 1
ks = 0

[[lights]]
point = {{ position = {f3(light)}, color = [1, 1, 1], intensity = {intensity:.9g}, attenuation = [0, 0, 1] }}

[[objects]]
mesh = {{ file = "{mesh}", normals = "flat" }}
material = "diffuse"
"""
    scene_path = os.path.join(out, "bunny.toml")
    open(scene_path, "w").write(toml)

    fov_m = math.degrees(2 * math.atan(math.tan(math.radians(FOV) / 2) * SIZE / (SIZE - 1)))
    scene = mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": fov_m,
            "fov_axis": "x",
            "to_world": mi.ScalarTransform4f().look_at(origin=eye.tolist(), target=center.tolist(), up=[0, 1, 0]),
            "sampler": {"type": "stratified", "sample_count": 1, "jitter": False},
            "film": {"type": "hdrfilm", "width": SIZE, "height": SIZE, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
        },
        "bunny": {"type": "obj", "filename": mesh, "face_normals": True,
                  "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [albedo] * 3}}}},
        "light": {"type": "point", "position": light.tolist(), "intensity": {"type": "rgb", "value": [intensity] * 3}},
    })

    def ours(threads):
        stats = os.path.join(out, "ours.json")
        exr = os.path.join(out, "ours.exr")
        subprocess.run([a5, scene_path, "-o", exr, "--threads", str(threads), "-q", "--stats-json", stats], check=True)
        return json.load(open(stats))["seconds_render"], exr

    def theirs(threads):
        dr.set_thread_count(threads)
        start = time.perf_counter()
        image = mi.render(scene, spp=1)
        dr.sync_thread()
        seconds = time.perf_counter() - start
        return seconds, np.array(image)

    times = {}
    for threads in (1, 2):
        for _ in range(rounds):
            t, exr = ours(threads)
            times.setdefault(("a5", threads), []).append(t)
            t, image = theirs(threads)
            times.setdefault(("mitsuba", threads), []).append(t)

    # The images: ours (linear EXR) against π·Mitsuba.
    a = np.array(mi.Bitmap(exr).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False))[..., :3]
    b = image[..., :3] * math.pi
    mi.Bitmap(b.astype(np.float32)).write(os.path.join(out, "mitsuba-times-pi.exr"))
    diff = np.abs(a - b)
    srgb = lambda x: np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.clip(x, 0.0031308, None), 1 / 2.4) - 0.055)
    levels = np.abs(np.round(255 * srgb(np.clip(a, 0, 1))) - np.round(255 * srgb(np.clip(b, 0, 1)))).max(axis=2)
    hit = (a.max(axis=2) > 0) | (b.max(axis=2) > 0)
    off = int(np.sum(levels > 1))
    print(f"images: mean |a5 − π·Mitsuba| = {diff.mean():.2e} (mean value {a.mean():.3f}), max {diff.max():.3f}; "
          f"{off} of {SIZE * SIZE} pixels differ by more than one 8-bit level ({100 * off / hit.sum():.2f}% of the lit/covered ones)")
    subprocess.run([a5, "compare", exr, os.path.join(out, "mitsuba-times-pi.exr")], check=False)
    agree = off <= 0.01 * hit.sum() and diff.mean() < 2e-3
    print("the images agree" if agree else "THE IMAGES DISAGREE")
    print("\n| renderer | 1 thread (s) | 2 threads (s) |\n|---|--:|--:|")
    for r in ("a5", "mitsuba"):
        print(f"| {'a5 (shadows on)' if r == 'a5' else 'Mitsuba 3 ' + mi.__version__ + ' scalar_rgb, direct'} | "
              f"{statistics.median(times[(r, 1)]):.4f} | {statistics.median(times[(r, 2)]):.4f} |")
    for t in (1, 2):
        print(f"Mitsuba / a5 at {t} thread{'s' if t > 1 else ''}: "
              f"{statistics.median(times[('mitsuba', t)]) / statistics.median(times[('a5', t)]):.2f}×")
    sys.exit(0 if agree else 1)


if __name__ == "__main__":
    main()
