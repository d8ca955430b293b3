"""``ppj bench --accuracy``, frames: the error of a frame's pixels, blue noise against white.

The experiment (issue 22, item 4): a 128 x 128 frame, spp 1, 2, 4 and 16, the same integrand in every
pixel (smooth: exp(-((u0 - 0.3)^2 + (u1 - 0.6)^2) / 0.1); step: 1 where u0 cos 0.6 + u1 sin 0.6 < 0.5),
pair 0 of each sample. A frame is ``ppj.generate_frame(spp, seed, width=128, height=128, algorithm=A)``;
against it, one seed per pixel: ``ppj.generate_many(spp, seeds)`` (white noise). For a set of 8 frames
(8 seeds): the error image e = estimate - exact with its mean removed per frame; the periodogram
|FFT(e)|^2 averaged over the 8 frames; LF = its mean over 0 < |f| < 0.125 cycles per pixel over its
mean over every non-DC bin (white noise: 1.0); peak = its largest non-DC bin over that mean; and the
per-pixel RMSE (over pixels and frames, mean not removed) over that of one seed per pixel. Every
figure is given as the mean and the range over SETS independent sets of 8 frames; the RMSE ratio also
pooled over every set (a frame's pixels share the top digits of its scramble, so one set of 8 frames
measures it to about 10%).

The map comparison (docs/ALGORITHM.md, "The choice of scramble") runs the same experiment over
pmj02-1 with the pixel blocks of four maps: the plain Morton index, a base-4 nested scramble with a
full permutation of each digit (the scheme of Blender Cycles 4.2), the base-2 Owen scramble of the
Morton bits alone (these three written here in numpy over ppj.generate), and the frames' own map
(ppj.generate_frame: keyed trades of x and y per digit, then the base-2 scramble).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

SIZE = 128
SPPS = (1, 2, 4, 16)
FRAMES = 8
SETS = 8
QUICK_SETS = 2
LF_RADIUS = 0.125  # cycles per pixel: a quarter of Nyquist
TARGET_ALGORITHMS = ("pmj02-1", "sobol-1")
FIGURE_NAMES = {"lf": "LF", "peak": "peak", "rmse_ratio": "RMSE ratio"}
_C, _S = math.cos(0.6), math.sin(0.6)


def _smooth(u0: np.ndarray, u1: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.exp(-((u0 - 0.3) ** 2 + (u1 - 0.6) ** 2) / 0.1)
    return out


def _step(u0: np.ndarray, u1: np.ndarray) -> np.ndarray:
    out: np.ndarray = (u0 * _C + u1 * _S < 0.5).astype(np.float64)
    return out


def _gauss_1d(c: float) -> float:
    """The integral of exp(-(u - c)^2 / 0.1) over [0, 1]."""
    r = math.sqrt(0.1)
    return r * math.sqrt(math.pi) / 2 * (math.erf((1 - c) / r) + math.erf(c / r))


# name -> (formula, f, exact integral). The step's region is the triangle under the line, which
# meets the axes at 0.5 / cos 0.6 < 1 and 0.5 / sin 0.6 < 1: area 0.125 / (cos 0.6 sin 0.6).
INTEGRANDS: dict[str, tuple[str, Callable[[np.ndarray, np.ndarray], np.ndarray], float]] = {
    "smooth": ("exp(-((u0-0.3)^2 + (u1-0.6)^2) / 0.1)", _smooth, _gauss_1d(0.3) * _gauss_1d(0.6)),
    "step": ("u0 cos 0.6 + u1 sin 0.6 < 0.5", _step, 0.125 / (_C * _S)),
}


def available(ppj: Any) -> bool:
    return hasattr(ppj, "generate_frame")


def _frame_seed(set_index: int, frame: int) -> int:
    return 1 + set_index * FRAMES + frame


def _pixel_seeds(set_index: int, frame: int) -> np.ndarray:
    base = (1 << 40) + _frame_seed(set_index, frame) * SIZE * SIZE
    return np.arange(base, base + SIZE * SIZE, dtype=np.uint64)


def _estimates(samples: np.ndarray) -> dict[str, np.ndarray]:
    """Per-pixel estimates of each integrand from samples of shape (SIZE, SIZE, spp, 2)."""
    u0, u1 = samples[..., 0], samples[..., 1]
    return {name: f(u0, u1).mean(axis=2) for name, (_, f, _) in INTEGRANDS.items()}


def spectrum_measures(errors: list[np.ndarray]) -> tuple[float, float, float, np.ndarray]:
    """(LF, peak, axis ratio, the averaged periodogram) of a set of error images. The axis ratio: the mean
    low-frequency power along the horizontal axis (|fx| < 0.125, |fy| < 0.02) over that along the vertical (1.0
    for an isotropic spectrum)."""
    power = np.zeros((SIZE, SIZE))
    for e in errors:
        power += np.abs(np.fft.fft2(e - e.mean())) ** 2
    power /= len(errors)
    fy = np.fft.fftfreq(SIZE)[:, None]
    fx = np.fft.fftfreq(SIZE)[None, :]
    radius = np.sqrt(fx * fx + fy * fy)
    non_dc = radius > 0
    mean = float(power[non_dc].mean())
    lf = float(power[non_dc & (radius < LF_RADIUS)].mean()) / mean
    peak = float(power[non_dc].max()) / mean
    ax, ay = np.abs(fx) + 0 * fy, np.abs(fy) + 0 * fx
    along_x = float(power[(ax > 0) & (ax < LF_RADIUS) & (ay < 0.02)].mean())
    along_y = float(power[(ay > 0) & (ay < LF_RADIUS) & (ax < 0.02)].mean())
    return lf, peak, along_x / along_y, power


def _one_set(
    make_frame: Callable[[int, int], np.ndarray], ppj: Any, algorithm: str, spp: int, set_index: int
) -> dict[str, dict[str, Any]]:
    frame_errors: dict[str, list[np.ndarray]] = {name: [] for name in INTEGRANDS}
    pixel_errors: dict[str, list[np.ndarray]] = {name: [] for name in INTEGRANDS}
    for f in range(FRAMES):
        frame = make_frame(spp, _frame_seed(set_index, f))
        white = ppj.generate_many(spp, _pixel_seeds(set_index, f), algorithm=algorithm, dtype="float64")
        white = white.reshape(SIZE, SIZE, spp, 2)
        for name, estimate in _estimates(frame).items():
            frame_errors[name].append(estimate - INTEGRANDS[name][2])
        for name, estimate in _estimates(white).items():
            pixel_errors[name].append(estimate - INTEGRANDS[name][2])
    out: dict[str, dict[str, Any]] = {}
    for name in INTEGRANDS:
        lf, peak, axis, power = spectrum_measures(frame_errors[name])
        white_lf, white_peak, _, white_power = spectrum_measures(pixel_errors[name])
        rmse = math.sqrt(float(np.mean(np.square(frame_errors[name]))))
        white_rmse = math.sqrt(float(np.mean(np.square(pixel_errors[name]))))
        out[name] = {
            "lf": lf,
            "peak": peak,
            "axis_ratio": axis,
            "rmse": rmse,
            "rmse_one_seed_per_pixel": white_rmse,
            "rmse_ratio": rmse / white_rmse,
            "lf_one_seed_per_pixel": white_lf,
            "peak_one_seed_per_pixel": white_peak,
            "_power": power,
            "_white_power": white_power,
            "_error": frame_errors[name][0],
            "_white_error": pixel_errors[name][0],
        }
    return out


def _summary(values: list[float]) -> dict[str, Any]:
    return {"mean": float(np.mean(values)), "min": float(min(values)), "max": float(max(values)), "sets": values}


def _experiment(
    make_frame: Callable[[int, int], np.ndarray], ppj: Any, algorithm: str, sets: int, tick: Callable[[], None]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """({integrand: {spp: {figure: summary}}}, the first set's pictures at spp 4)."""
    figures: dict[str, dict[str, dict[str, Any]]] = {name: {} for name in INTEGRANDS}
    pictures: dict[str, Any] = {}
    for spp in SPPS:
        per_set = [_one_set(make_frame, ppj, algorithm, spp, k) for k in range(sets)]
        tick()
        for name in INTEGRANDS:
            figures[name][str(spp)] = {
                key: _summary([s[name][key] for s in per_set])
                for key in (
                    "lf",
                    "peak",
                    "axis_ratio",
                    "rmse_ratio",
                    "rmse",
                    "rmse_one_seed_per_pixel",
                    "lf_one_seed_per_pixel",
                )
            }
            # Every set's frames together: a frame's pixels share the top digits of its scramble, so one
            # set's RMSE moves with its few frames; the pooled ratio is the better estimate.
            frame_mse = sum(s[name]["rmse"] ** 2 for s in per_set)
            white_mse = sum(s[name]["rmse_one_seed_per_pixel"] ** 2 for s in per_set)
            figures[name][str(spp)]["rmse_ratio_pooled"] = math.sqrt(frame_mse / white_mse)
        if spp == 4:
            pictures = {name: {k: v for k, v in per_set[0][name].items() if k.startswith("_")} for name in INTEGRANDS}
    return figures, pictures


# ---- the maps compared (numpy, over ppj.generate) ----------------------------------------------

_M32 = np.uint64(0xFFFFFFFF)


def _morton(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    def spread(v: np.ndarray) -> np.ndarray:
        v = v.astype(np.uint64) & np.uint64(0xFFFF)
        for shift, mask in ((8, 0x00FF00FF), (4, 0x0F0F0F0F), (2, 0x33333333), (1, 0x55555555)):
            v = (v | (v << np.uint64(shift))) & np.uint64(mask)
        return v

    out: np.ndarray = spread(x) | (spread(y) << np.uint64(1))
    return out


def _hash32(x: np.ndarray) -> np.ndarray:
    """A 32-bit integer mixer (C. Wellons' "lowbias32" from hash-prospector), for the base-4 permutations."""
    x = x & _M32
    x ^= x >> np.uint64(16)
    x = (x * np.uint64(0x7FEB352D)) & _M32
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(0x846CA68B)) & _M32
    x ^= x >> np.uint64(16)
    return x


def _base4_scramble(m: np.ndarray, levels: int, key: int) -> np.ndarray:
    """Digit j of m (from the top) through the permutation of {0, 1, 2, 3} that a hash of the key and the
    digits above picks from all 24 (Fisher-Yates on a packed table of four 2-bit entries)."""
    out = np.zeros_like(m)
    for j in range(levels - 1, -1, -1):
        digit = (m >> np.uint64(2 * j)) & np.uint64(3)
        prefix = (m >> np.uint64(2 * j + 2)) | (np.uint64(1) << np.uint64(2 * (levels - 1 - j)))
        pick = (_hash32(prefix + np.uint64(key)) * np.uint64(24)) >> np.uint64(32)
        table = np.full(m.shape, 0xE4, dtype=np.uint64)
        for i, j_of in (
            (3, pick % np.uint64(4)),
            (2, (pick // np.uint64(4)) % np.uint64(3)),
            (1, pick // np.uint64(12)),
        ):
            a = (table >> np.uint64(2 * i)) & np.uint64(3)
            b = (table >> (np.uint64(2) * j_of)) & np.uint64(3)
            t = a ^ b
            table ^= (t << np.uint64(2 * i)) ^ (t << (np.uint64(2) * j_of))
        out |= ((table >> (np.uint64(2) * digit)) & np.uint64(3)) << np.uint64(2 * j)
    return out


def _reverse(v: np.ndarray) -> np.ndarray:
    for shift, mask in ((1, 0x55555555), (2, 0x33333333), (4, 0x0F0F0F0F), (8, 0x00FF00FF)):
        s, m = np.uint64(shift), np.uint64(mask)
        v = ((v >> s) & m) | ((v & m) << s)
    return ((v >> np.uint64(16)) | (v << np.uint64(16))) & _M32


def _owen_scramble(v: np.ndarray, key: int) -> np.ndarray:
    """ppj_owen_scramble (owen.glsl) in numpy: the hash in the bit-reversed domain."""
    k = np.uint64(key)
    h = _reverse(v)
    h ^= (h * np.uint64(0x3D20ADEA)) & _M32
    h = (h + k) & _M32
    h = (h * ((k >> np.uint64(16)) | np.uint64(1))) & _M32
    h ^= (h * np.uint64(0x05526C56)) & _M32
    h ^= (h * np.uint64(0x53A22864)) & _M32
    return _reverse(h)


def _mapped_frame(ppj: Any, spp: int, seed: int, scramble: str) -> np.ndarray:
    levels = int(math.log2(SIZE))
    block = 1 << (spp - 1).bit_length()
    y, x = np.mgrid[0:SIZE, 0:SIZE]
    m = _morton(x.ravel(), y.ravel())
    key = int(_hash32(np.array([seed], dtype=np.uint64))[0])
    if scramble == "base4":
        m = _base4_scramble(m, levels, key)
    elif scramble == "owen2":
        shift = np.uint64(32 - 2 * levels)
        m = _owen_scramble(m << shift, key) >> shift
    where = m.astype(np.int64)[:, None] * block + np.arange(spp)[None, :]
    sequence = ppj.generate(4**levels * block, seed, algorithm="pmj02-1", dtype="float64")
    out: np.ndarray = sequence[where].reshape(SIZE, SIZE, spp, 2)
    return out


MAPS = {
    "plain Morton index": "plain",
    "base-4 nested scramble, full permutations of each digit (as Cycles 4.2)": "base4",
    "base-2 Owen scramble of the Morton bits alone": "owen2",
    "keyed x/y trades, then the base-2 Owen scramble (ppj frames)": "frame",
}


def _maps(ppj: Any, sets: int, tick: Callable[[], None]) -> dict[str, Any]:
    out: dict[str, Any] = {}

    def maker(kind: str) -> Callable[[int, int], np.ndarray]:
        def make(spp: int, seed: int) -> np.ndarray:
            if kind == "frame":
                frame: np.ndarray = ppj.generate_frame(spp, seed, width=SIZE, height=SIZE, dtype="float64")
                return frame
            return _mapped_frame(ppj, spp, seed, kind)

        return make

    for label, kind in MAPS.items():
        out[label], _ = _experiment(maker(kind), ppj, "pmj02-1", sets, tick)
    return out


# ---- the run -------------------------------------------------------------------------------------


def algorithms(ppj: Any) -> list[str]:
    return list(ppj.ALGORITHMS)


def steps(ppj: Any, quick: bool) -> int:
    return len(SPPS) * (len(algorithms(ppj)) + (0 if quick else len(MAPS))) if available(ppj) else 0


def run(ppj: Any, quick: bool, tick: Callable[[], None]) -> dict[str, Any]:
    """Every algorithm's frames against one seed per pixel, and (not quick) the maps compared."""
    sets = QUICK_SETS if quick else SETS
    result: dict[str, Any] = {
        "size": SIZE,
        "spps": list(SPPS),
        "frames_per_set": FRAMES,
        "sets": sets,
        "integrands": {name: formula for name, (formula, _, _) in INTEGRANDS.items()},
        "methods": {},
        "maps": {},
    }
    pictures: dict[str, Any] = {}
    for algorithm in algorithms(ppj):

        def make(spp: int, seed: int, algorithm: str = algorithm) -> np.ndarray:
            frame: np.ndarray = ppj.generate_frame(
                spp, seed, width=SIZE, height=SIZE, algorithm=algorithm, dtype="float64"
            )
            return frame

        result["methods"][algorithm], pictures[algorithm] = _experiment(make, ppj, algorithm, sets, tick)
    if not quick:
        result["maps"] = _maps(ppj, sets, tick)
    result["_pictures"] = pictures
    result["targets"] = targets(result)
    return result


def targets(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The done-when figures of pmj02-1 (and sobol-1) at every spp: LF and peak as the mean over the sets, the RMSE
    ratio pooled over them (each set's figure is an estimate: the worst set is listed beside)."""
    out = []
    limits = [("smooth", "lf", 0.3), ("step", "lf", 0.5), ("smooth", "peak", 10.0), ("step", "peak", 10.0)]
    limits += [("smooth", "rmse_ratio", 1.1), ("step", "rmse_ratio", 1.1)]
    for algorithm in TARGET_ALGORITHMS:
        if algorithm not in result["methods"]:
            continue
        for integrand, figure, limit in limits:
            for spp in result["spps"]:
                per = result["methods"][algorithm][integrand][str(spp)]
                # The figure of the method: LF and peak averaged over the sets, the RMSE ratio pooled.
                value = per["rmse_ratio_pooled"] if figure == "rmse_ratio" else per[figure]["mean"]
                out.append(
                    {
                        "what": f"{algorithm} frames, {integrand}, spp {spp}: {FIGURE_NAMES[figure]}",
                        "target": f"<= {limit:g}",
                        "value": value,
                        "worst_set": per[figure]["max"],
                        "unit": "",
                        "met": "yes" if value <= limit else "no",
                    }
                )
    return out
