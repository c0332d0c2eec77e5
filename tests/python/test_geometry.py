"""vita.geometry.pseudo_labels on numpy: analytic cases, the same values as the `vita pseudo-labels`
program, zero-copy input, layout and dtype errors, the error tree, and the GIL released."""
import concurrent.futures
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import vita

PROGRAM = pathlib.Path(os.environ.get("VITA_PROGRAM", pathlib.Path(vita.__file__).parents[2] / "bin" / "vita"))


def ground(h=48, w=64, dtype=np.float32, block=True):
    """The inverse depth of flat ground (linear in the row), with a raised block."""
    d = np.repeat(np.linspace(0.1, 1.0, h)[:, None], w, axis=1).astype(dtype)
    if block:
        d[20:30, 30:40] += 0.3
    return d, np.ones((h, w), np.uint8)


def test_flat_ground_has_no_risk_and_a_block_has_elevation_risk():
    d, mask = ground(block=False)
    flat = vita.geometry.pseudo_labels(d, mask)
    assert flat["slope"].max() < 1e-4 and flat["elevation"].max() < 1e-4
    assert flat["valid_pixels"] > 0.9 * d.size and not flat["used_fallback"]
    d, mask = ground()
    r = vita.geometry.pseudo_labels(d, mask)
    assert r["elevation"][22:28, 32:38].min() > 0.3 and r["elevation"][40:, :20].max() < 0.05
    assert r["slope"].dtype == np.float32 and r["slope"].shape == d.shape
    assert vita.geometry.pseudo_labels(d.astype(np.float64), mask)["slope"].dtype == np.float64


@pytest.mark.skipif(not PROGRAM.exists(), reason=f"the vita program is not built ({PROGRAM}; set VITA_PROGRAM)")
def test_equal_to_the_vita_program_to_the_last_bit(tmp_path):
    d, mask = ground()
    for folder in ("depth", "labels"):
        (tmp_path / folder).mkdir()
    np.save(tmp_path / "depth" / "a.npy", d)
    np.save(tmp_path / "labels" / "a.npy", mask)
    subprocess.run([str(PROGRAM), "pseudo-labels", "--depth", str(tmp_path / "depth"), "--labels",
                    str(tmp_path / "labels"), "--out", str(tmp_path / "out"), "--depth-kind", "inverse_depth",
                    "--threads", "1"], check=True, capture_output=True)
    r = vita.geometry.pseudo_labels(d, mask, depth_kind=vita.geometry.depth_kind.inverse_depth)
    assert np.array_equal(r["slope"], np.load(tmp_path / "out" / "a_slope.npy"))
    assert np.array_equal(r["elevation"], np.load(tmp_path / "out" / "a_elevation.npy"))


def test_c_ordered_input_is_read_in_place_and_f_ordered_copied_once():
    d, mask = ground()
    r = vita.geometry.pseudo_labels(d, mask)
    assert not r["copied"]
    f = vita.geometry.pseudo_labels(np.asfortranarray(d), mask.astype(bool))
    assert f["copied"] and np.array_equal(f["slope"], r["slope"]) and np.array_equal(f["elevation"], r["elevation"])
    assert r["slope"].flags.owndata is False and r["slope"].base is not None  # adopted C++ memory, not a copy


def test_metric_depth_with_intrinsics():
    h, w = 48, 64
    v = np.arange(h)[:, None] + np.zeros((1, w))
    depth = (1.5 * 500.0 / np.maximum(v - 10.0, 1.0)).astype(np.float64)  # a camera 1.5 m above flat ground
    r = vita.geometry.pseudo_labels(depth, np.ones((h, w), bool), depth_kind=vita.geometry.depth_kind.depth,
                                    intrinsics=(500.0, 500.0, w / 2, 10.0), scale=vita.geometry.scale_rule.none)
    assert r["slope"][20:, :].max() < 1e-3


def test_the_robust_plane_fit_is_not_lifted_by_a_mislabelled_obstacle():
    d, mask = ground(block=False)
    d[10:30, 10:50] += 0.3  # a large obstacle inside the traversable mask lifts the least-squares plane
    plain = vita.geometry.pseudo_labels(d, mask)
    robust = vita.geometry.pseudo_labels(d, mask, plane_fit=vita.geometry.irls(iterations=10))
    assert robust["elevation"][15:25, 20:40].mean() > plain["elevation"][15:25, 20:40].mean() + 0.03
    assert robust["elevation"][40:].max() < 1e-3 and plain["elevation"][40:].max() < 1e-3
    assert repr(vita.geometry.irls()) == "vita.geometry.irls(iterations=10, tukey_c=4.685)"
    with pytest.raises(vita.ArgumentError, match="'iterations'"):
        vita.geometry.pseudo_labels(d, mask, plane_fit=vita.geometry.irls(iterations=0))
    with pytest.raises(TypeError, match="argument 'plane_fit'"):
        vita.geometry.pseudo_labels(d, mask, plane_fit="irls")


def test_bad_arrays_raise_value_errors_naming_the_argument():
    d, mask = ground()
    with pytest.raises(ValueError, match="argument 'depth' is neither C- nor F-contiguous"):
        vita.geometry.pseudo_labels(d[:, ::2], mask[:, ::2])
    with pytest.raises(ValueError, match="argument 'depth' has dtype int32"):
        vita.geometry.pseudo_labels(d.astype(np.int32), mask)
    with pytest.raises(ValueError, match="argument 'traversable' has dtype float32"):
        vita.geometry.pseudo_labels(d, mask.astype(np.float32))
    with pytest.raises(ValueError, match="argument 'depth' has 3 dimensions"):
        vita.geometry.pseudo_labels(d[None], mask)
    with pytest.raises(vita.ShapeMismatchError, match="'traversable'"):
        vita.geometry.pseudo_labels(d, mask[:10])
    with pytest.raises(vita.ArgumentError, match="'beta'"):
        vita.geometry.pseudo_labels(d, mask, beta=0.0)


def test_an_empty_mask_is_a_degenerate_ground_plane_and_the_fallback_fits_the_prior_region():
    d, mask = ground()
    with pytest.raises(vita.EmptyTraversableError) as e:
        vita.geometry.pseudo_labels(d, np.zeros_like(mask))
    assert isinstance(e.value, vita.DegenerateGroundPlaneError) and isinstance(e.value, ValueError)
    assert vita.geometry.pseudo_labels(d, np.zeros_like(mask), fallback=True)["used_fallback"]
    with pytest.raises(vita.NoValidDepthError):
        vita.geometry.pseudo_labels(np.zeros_like(d), mask)


def loop_rate_while(work):
    """Iterations per second of a Python loop in this thread while `work` runs in another one: high
    where `work` releases the GIL, near zero where it holds it."""
    done, ticks = threading.Event(), 0
    worker = threading.Thread(target=lambda: (work(), done.set()))
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
    elapsed = time.perf_counter() - start
    worker.join()
    return ticks / elapsed, elapsed


def test_the_gil_is_released_while_labelling():
    d, mask = ground(h=1024, w=1024)
    labelling, seconds = loop_rate_while(lambda: [vita.geometry.pseudo_labels(d, mask) for _ in range(5)])
    sleeping, _ = loop_rate_while(lambda: time.sleep(seconds))  # releases the GIL by definition
    holding, _ = loop_rate_while(lambda: sum(range(3 * 10**7)))  # a C loop that holds it: the method's control
    assert labelling > 0.2 * sleeping, (labelling, sleeping)
    assert holding < 0.2 * sleeping, (holding, sleeping)


def test_a_thread_pool_gives_the_serial_results():
    images = [ground()[0] * (1 + 0.1 * i) for i in range(4)]
    mask = ground()[1]
    serial = [vita.geometry.pseudo_labels(d, mask)["elevation"] for d in images]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        parallel = list(pool.map(lambda d: vita.geometry.pseudo_labels(d, mask)["elevation"], images))
    assert all(np.array_equal(a, b) for a, b in zip(serial, parallel))
