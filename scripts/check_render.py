#!/usr/bin/env python3
"""Check that SAPIEN 3 can create a render device and take pictures.

Creates ``sapien.Scene()``, adds a box and a camera, takes one picture and
reads the RGB picture plus a segmentation picture.  Exits 0 on success,
1 when no rendering device can be created or a picture is wrong.

Usage: python scripts/check_render.py [--shader default|minimal] [--quiet]

If ``VK_ICD_FILENAMES`` is unset and ``<repo>/.cache/vulkan/icd.json`` exists
(written by ``scripts/setup_vulkan.sh``), it is used, the same way the
package does before importing sapien.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _use_project_icd() -> None:
    icd = REPO / ".cache" / "vulkan" / "icd.json"
    if not os.environ.get("VK_ICD_FILENAMES") and icd.is_file():
        os.environ["VK_ICD_FILENAMES"] = str(icd)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shader", choices=["default", "minimal", "both"], default="both")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--no-project-icd", action="store_true",
                    help="do not fall back to .cache/vulkan/icd.json")
    args = ap.parse_args()
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))

    if not args.no_project_icd:
        _use_project_icd()
    say(f"VK_ICD_FILENAMES={os.environ.get('VK_ICD_FILENAMES', '')}")

    t0 = time.perf_counter()
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Failed to find system libvulkan" fallback warning
        import numpy as np
        import sapien
    say(f"sapien {sapien.__version__} imported in {time.perf_counter() - t0:.2f}s")

    shaders = ["minimal", "default"] if args.shader == "both" else [args.shader]
    try:
        for shader in shaders:
            _check(shader, args.size, say, np, sapien)
    except RuntimeError as e:  # "failed to find a rendering device", etc.
        print(f"check_render: FAILED: {e}", file=sys.stderr)
        return 1
    except AssertionError as e:
        print(f"check_render: FAILED (bad picture): {e}", file=sys.stderr)
        return 1
    say("check_render: OK")
    return 0


def _check(shader, size, say, np, sapien) -> None:
    sapien.render.set_camera_shader_dir(shader)
    if shader == "minimal":
        sapien.render.set_picture_format("Color", "r8g8b8a8unorm")
        sapien.render.set_picture_format("PositionSegmentation", "r16g16b16a16sint")

    t0 = time.perf_counter()
    scene = sapien.Scene()
    t_scene = time.perf_counter() - t0
    scene.set_ambient_light([0.5, 0.5, 0.5])
    scene.add_directional_light([0, 1, -1], [0.8, 0.8, 0.8])

    builder = scene.create_actor_builder()
    builder.add_box_visual(half_size=[0.5, 0.5, 0.5], material=[0.9, 0.1, 0.1])
    box = builder.build_kinematic(name="box")
    box.set_pose(sapien.Pose([0, 0, 0.5]))

    cam = scene.add_camera("cam", size, size, 1.0, 0.05, 50.0)
    cam.entity.set_pose(sapien.Pose([-3, 0, 0.5]))  # looks along +x at the box

    t1 = time.perf_counter()
    scene.update_render()
    cam.take_picture()
    rgb = cam.get_picture("Color")
    if shader == "minimal":
        seg = cam.get_picture("PositionSegmentation")[..., 3]
    else:
        seg = cam.get_picture("Segmentation")[..., 1]
    t_first = time.perf_counter() - t1

    t2 = time.perf_counter()
    n = 10
    for _ in range(n):
        scene.update_render()
        cam.take_picture()
        cam.get_picture("Color")
    t_next = (time.perf_counter() - t2) / n

    rgb = np.asarray(rgb)
    seg = np.asarray(seg)
    assert rgb.shape[:2] == (size, size), f"rgb shape {rgb.shape}"
    assert seg.shape == (size, size), f"seg shape {seg.shape}"
    ids = set(np.unique(seg).tolist())
    box_id = box.per_scene_id
    assert box_id in ids, f"box id {box_id} not in segmentation ids {sorted(ids)}"
    centre = rgb[size // 2, size // 2]
    red = float(centre[0]) if rgb.dtype == np.uint8 else float(centre[0]) * 255
    assert red > 50, f"centre pixel {centre} is not red"
    frac = float((seg == box_id).mean())

    say(f"[{shader}] device: {sapien.render.get_device_summary().strip().splitlines()[0] if hasattr(sapien.render, 'get_device_summary') else '?'}")
    say(f"[{shader}] scene {t_scene:.2f}s, first picture {t_first:.2f}s, "
        f"next pictures {t_next * 1e3:.1f} ms; rgb {rgb.shape} {rgb.dtype}, "
        f"seg {seg.shape} {seg.dtype} ids {sorted(ids)}, box covers {frac:.0%}")


if __name__ == "__main__":
    sys.exit(main())
