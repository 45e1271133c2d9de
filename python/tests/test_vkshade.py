"""The Python module against the library's own behaviour: images, the truth, the measures,
explain, errors, and the GIL released while the device works. Run by tests/python.rs (the
test suite), under the validation layer (VKSHADE_VALIDATE=1)."""

import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import vkshade

ROOT = pathlib.Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "assets" / "scenes" / "default.toml"


def sphere(segments=16, width=96, height=72):
    """A dict with the scene file's fields: one glossy sphere, one point light."""
    return {
        "image": {"width": width, "height": height},
        "camera": {"eye": [0.0, 0.4, 3.2], "target": [0.0, 0.0, 0.0]},
        "objects": [
            {
                "shape": {"kind": "sphere", "segments": segments},
                "material": {"color": [0.8, 0.4, 0.3], "specular": 0.6, "shininess": 40.0},
            }
        ],
        "lights": [{"kind": "point", "position": [2.0, 3.0, 4.0]}],
    }


def test_render_a_scene_file_as_linear_float_with_coverage():
    img = vkshade.render(DEFAULT, width=80, height=60)
    assert img.shape == (60, 80, 4) and img.dtype == np.float32
    covered = img[..., 3] > 0.5
    assert 0.05 < covered.mean() < 0.95, "the object fills part of the frame"
    assert img[covered, :3].mean() > 0.05, "not a black image"
    assert set(np.unique(img[..., 3])) <= {0.0, 1.0}


def test_a_dict_scene_renders_every_mode_and_the_modes_differ():
    images = {m: vkshade.render(sphere(), mode=m) for m in vkshade.modes()}
    assert list(images) == ["flat", "gouraud", "phong", "quadratic", "adaptive", "normals"]
    for m, img in images.items():
        assert img.shape == (72, 96, 4), m
        assert img[..., :3].max() > 0.3, m
    assert np.abs(images["flat"] - images["phong"]).max() > 0.05
    assert np.abs(images["gouraud"] - images["phong"]).max() > 0.01


def test_uint8_is_the_float_image_quantised():
    f = vkshade.render(sphere(), mode="phong")
    b = vkshade.render(sphere(), mode="phong", dtype="uint8")
    assert b.shape == (72, 96, 3) and b.dtype == np.uint8
    expected = np.round(np.clip(f[..., :3], 0.0, 1.0) * 255.0)
    assert np.abs(b.astype(float) - expected).max() <= 1.0


def test_uint8_is_within_a_step_of_the_clis_png(tmp_path):
    from PIL import Image  # matplotlib's dependency

    render = os.environ.get("VKSHADE_RENDER")
    assert render, "VKSHADE_RENDER names the render binary (tests/python.rs sets it)"
    png = tmp_path / "default.png"
    subprocess.run([render, str(DEFAULT), "-o", str(png)], check=True, capture_output=True)
    cli = np.asarray(Image.open(png).convert("RGB")).astype(int)
    mine = vkshade.render(DEFAULT, dtype="uint8").astype(int)
    assert cli.shape == mine.shape == (600, 800, 3)
    difference = np.abs(cli - mine)
    assert difference.max() <= 1 and (difference > 0).mean() < 1e-3


def test_truth_and_compare_give_the_benchmarks_measures():
    t = vkshade.truth(sphere(), samples=2)
    assert t.shape == (72, 96, 4) and t.dtype == np.float64
    errors = {m: vkshade.compare(vkshade.render(sphere(), mode=m), t) for m in ("flat", "gouraud", "phong")}
    for m, e in errors.items():
        assert set(e) == {"interior", "silhouette", "ssim", "false_steps"}, m
        assert set(e["interior"]) == {"pixels", "rmse", "max_abs", "p99", "psnr_db", "over_1_255", "over_8_255"}
        assert e["interior"]["pixels"] > 1000, m
        assert 0.0 < e["ssim"] <= 1.0
    rmse = {m: e["interior"]["rmse"] for m, e in errors.items()}
    assert rmse["phong"] < rmse["gouraud"] < rmse["flat"], rmse
    # The truth against itself: nothing but the image's float32 rounding.
    same = vkshade.compare(t, t)
    assert same["interior"]["max_abs"] < 1e-6 and same["ssim"] > 0.999999


def test_explain_is_the_features_as_data():
    e = vkshade.explain(sphere())
    assert e["point_lights"] == 1 and e["directional_lights"] == 0
    assert e["specular"] is True and e["depth_cue"] is False
    assert e["mode"] == "phong" and e["triangles"] > 0
    assert "lights:" in e["text"]
    assert vkshade.explain(DEFAULT, mode="flat")["mode"] == "flat"


def error_of(call):
    with pytest.raises(vkshade.Error) as info:
        call()
    return str(info.value)


def test_errors_name_the_file_field_and_fix():
    assert "width=0" in error_of(lambda: vkshade.render(sphere(), width=0))
    bad_width = sphere()
    bad_width["image"]["width"] = 0
    assert "image.width" in error_of(lambda: vkshade.render(bad_width))
    message = error_of(lambda: vkshade.render(sphere(), mode="glossy"))
    assert "glossy" in message and "phong" in message
    missing = ROOT / "no-such-scene.toml"
    assert "no-such-scene.toml" in error_of(lambda: vkshade.render(missing))
    bad = sphere()
    bad["lights"][0]["colour"] = [1.0, 1.0, 1.0]
    message = error_of(lambda: vkshade.render(bad))
    assert message.startswith("<dict>: unknown field `colour`"), message
    assert "dtype" in error_of(lambda: vkshade.render(sphere(), dtype="int16"))
    assert "4" in error_of(lambda: vkshade.compare(np.zeros((4, 4, 3)), np.zeros((4, 4, 4))))
    assert "size" in error_of(lambda: vkshade.compare(np.zeros((4, 4, 4)), np.zeros((5, 4, 4))))
    # NaN or infinity is never measured as exact: the call names the pixels instead.
    truth = np.ones((4, 4, 4)) * 0.5
    for bad in (np.full((4, 4, 4), np.nan), np.where(np.arange(64).reshape(4, 4, 4) == 5, np.inf, 0.5)):
        message = error_of(lambda: vkshade.compare(bad, truth))
        assert "NaN or infinity" in message and "of its 16 pixels" in message, message
    assert "scene" in error_of(lambda: vkshade.render(42))


def test_the_gil_is_released_while_the_device_renders():
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        start = time.perf_counter()
        vkshade.render(sphere(segments=256, width=640, height=480), mode="phong")
        end = time.perf_counter()
    finally:
        done.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.02, "the render was too quick to tell"
    assert len(during) >= 5, f"{len(during)} ticks in {end - start:.3f} s: the GIL was held"


def test_one_device_serves_every_call():
    first = vkshade.device()
    vkshade.render(sphere(), mode="flat")
    second = vkshade.device()
    assert first == second and first["contexts"] == 1
    assert first["name"]


def test_a_gltf_file_is_a_scene_as_a_path_or_in_a_dict():
    box = ROOT / "assets" / "models" / "khronos" / "Box" / "Box.gltf"
    img = vkshade.render(box)
    covered = img[..., 3] > 0.5
    assert img.shape == (480, 640, 4) and 0.1 < covered.mean() < 0.9
    red = img[covered, :3].mean(axis=0)
    assert red[0] > 0.3 and red[1] < 0.05 and red[2] < 0.05, red
    same = vkshade.render({"gltf": {"file": str(box), "headlight": True}})
    assert np.abs(img - same).max() < 1e-6
    assert vkshade.explain(box)["directional_lights"] == 1, "the headlight"


def test_a_held_renderer_draws_what_render_draws_and_moves_its_camera():
    r = vkshade.Renderer(sphere(), modes=["gouraud", "phong"])
    assert r.modes == ["gouraud", "phong"] and "96×72" in repr(r)
    for m in r.modes:
        assert np.abs(r.render(m) - vkshade.render(sphere(), mode=m)).max() < 1e-6, m
    assert np.abs(r.render() - vkshade.render(sphere(), mode="gouraud")).max() < 1e-6
    assert "built for gouraud, phong" in error_of(lambda: r.render("flat"))

    moved = {"eye": [1.5, 0.8, 2.5], "target": [0.0, 0.0, 0.0]}
    r.update(camera=moved)
    there = dict(sphere(), camera=moved)
    assert np.abs(r.render("phong") - vkshade.render(there, mode="phong")).max() < 1e-6
    assert np.abs(r.render("phong") - vkshade.render(sphere(), mode="phong")).max() > 0.05

    lit = [{"kind": "point", "position": [-2.0, 1.0, 3.0], "diffuse": [0.2, 0.9, 0.3]}]
    r.update(lights=lit)
    there["lights"] = lit
    assert np.abs(r.render("phong") - vkshade.render(there, mode="phong")).max() < 1e-6
    # Other light kinds are other Features: the pipelines were specialised for a point light.
    sun = [{"kind": "directional", "direction": [0.0, -1.0, 0.0]}]
    refused = error_of(lambda: r.update(lights=sun))
    assert "Features" in refused or "light" in refused, refused
    assert np.abs(r.render("phong") - vkshade.render(there, mode="phong")).max() < 1e-6, \
        "a refused update leaves the renderer as it was"
    assert "camera.eye" in error_of(lambda: r.update(camera={"eye": [0.0, 0.0], "target": [0, 0, 0]}))
    assert "modes" in error_of(lambda: vkshade.Renderer(sphere(), modes=["phong", "gloss"]))
    assert vkshade.device()["contexts"] == 1


def test_a_held_renderer_is_faster_per_image_than_render_calls():
    scene = sphere(segments=64, width=192, height=144)
    r = vkshade.Renderer(scene, modes=["phong"])
    r.render()
    vkshade.render(scene, mode="phong")

    def median_ms(call, n=7):
        times = []
        for _ in range(n):
            start = time.perf_counter()
            call()
            times.append(time.perf_counter() - start)
        return 1e3 * sorted(times)[n // 2]

    held = median_ms(r.render)
    calls = median_ms(lambda: vkshade.render(scene, mode="phong"))
    print(f"held renderer {held:.1f} ms, render() call {calls:.1f} ms")
    assert held < 0.8 * calls, (held, calls)
