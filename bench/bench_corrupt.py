"""Baseline for bench/bench_corrupt.cpp: NumPy versions of representative ImageNet-C corruptions,
written from the published formulas and parameters of imagecorruptions
(github.com/bethgelab/imagecorruptions, imagecorruptions/corruptions.py). Only NumPy is used (this
machine has no scipy, skimage, PIL or OpenCV for Python), so corruptions that need them (the blurs
but motion blur, JPEG, pixelate, elastic) are not here; this is *not* the imagecorruptions package.

Usage:
  bench_corrupt.py FRAME.npy REPEATS
      FRAME.npy: uint8 (H, W, 3). Prints "<corruption>_ms=..." for each corruption: the time of
      its five severities one after the other, the best of REPEATS, in CPU time of the process
      (time.process_time: the machine is shared, and the C++ rows are compared in CPU time too).
"""
import math
import sys
import time

import numpy as np


def gaussian_noise(x, severity):
    c = [.08, .12, 0.18, 0.26, 0.38][severity - 1]
    x = np.array(x) / 255.
    return np.clip(x + np.random.normal(size=x.shape, scale=c), 0, 1) * 255


def shot_noise(x, severity):
    c = [60, 25, 12, 5, 3][severity - 1]
    x = np.array(x) / 255.
    return np.clip(np.random.poisson(x * c) / float(c), 0, 1) * 255


def impulse_noise(x, severity):
    # skimage.util.random_noise(mode='s&p', amount=a): a share a of the values flipped, half to 1
    a = [.03, .06, .09, 0.17, 0.27][severity - 1]
    x = np.array(x) / 255.
    flipped = np.random.random(x.shape) < a
    salted = np.random.random(x.shape) < 0.5
    out = x.copy()
    out[flipped & salted] = 1.0
    out[flipped & ~salted] = 0.0
    return np.clip(out, 0, 1) * 255


def contrast(x, severity):
    c = [0.4, .3, .2, .1, .05][severity - 1]
    x = np.array(x) / 255.
    means = np.mean(x, axis=(0, 1), keepdims=True)
    return np.clip((x - means) * c + means, 0, 1) * 255


def rgb2hsv(rgb):
    # skimage.color.rgb2hsv
    v = rgb.max(axis=-1)
    delta = rgb.ptp(axis=-1)
    with np.errstate(invalid='ignore', divide='ignore'):
        s = delta / v
    s[delta == 0.] = 0
    with np.errstate(invalid='ignore', divide='ignore'):
        idx = rgb[..., 0] == v
        h = np.where(idx, (rgb[..., 1] - rgb[..., 2]) / delta, 0.)
        idx = rgb[..., 1] == v
        h = np.where(idx, 2. + (rgb[..., 2] - rgb[..., 0]) / delta, h)
        idx = rgb[..., 2] == v
        h = np.where(idx, 4. + (rgb[..., 0] - rgb[..., 1]) / delta, h)
    h = (h / 6.) % 1.
    h[delta == 0.] = 0.
    return np.stack([h, s, v], axis=-1)


def hsv2rgb(hsv):
    # skimage.color.hsv2rgb
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    hi = np.floor(h * 6)
    f = h * 6 - hi
    p = v * (1 - s)
    q = v * (1 - f * s)
    t = v * (1 - (1 - f) * s)
    hi = np.stack([hi, hi, hi], axis=-1).astype(np.uint8) % 6
    out = np.choose(hi, np.stack([np.stack((v, t, p), axis=-1), np.stack((q, v, p), axis=-1),
                                  np.stack((p, v, t), axis=-1), np.stack((p, q, v), axis=-1),
                                  np.stack((t, p, v), axis=-1), np.stack((v, p, q), axis=-1)]))
    return out


def brightness(x, severity):
    c = [.1, .2, .3, .4, .5][severity - 1]
    x = np.array(x) / 255.
    x = rgb2hsv(x)
    x[:, :, 2] = np.clip(x[:, :, 2] + c, 0, 1)
    x = hsv2rgb(x)
    return np.clip(x, 0, 1) * 255


def plasma_fractal(mapsize, wibbledecay):
    maparray = np.empty((mapsize, mapsize), dtype=np.float64)
    maparray[0, 0] = 0
    stepsize = mapsize
    wibble = 100

    def wibbledmean(array):
        return array / 4 + wibble * np.random.uniform(-wibble, wibble, array.shape)

    while stepsize >= 2:
        cornerref = maparray[0:mapsize:stepsize, 0:mapsize:stepsize]
        squareaccum = cornerref + np.roll(cornerref, shift=-1, axis=0)
        squareaccum += np.roll(squareaccum, shift=-1, axis=1)
        maparray[stepsize // 2:mapsize:stepsize, stepsize // 2:mapsize:stepsize] = wibbledmean(squareaccum)
        drgrid = maparray[stepsize // 2:mapsize:stepsize, stepsize // 2:mapsize:stepsize]
        ulgrid = maparray[0:mapsize:stepsize, 0:mapsize:stepsize]
        ltsum = drgrid + np.roll(drgrid, 1, axis=0) + ulgrid + np.roll(ulgrid, -1, axis=1)
        maparray[0:mapsize:stepsize, stepsize // 2:mapsize:stepsize] = wibbledmean(ltsum)
        ttsum = drgrid + np.roll(drgrid, 1, axis=1) + ulgrid + np.roll(ulgrid, -1, axis=0)
        maparray[stepsize // 2:mapsize:stepsize, 0:mapsize:stepsize] = wibbledmean(ttsum)
        stepsize //= 2
        wibble /= wibbledecay
    maparray -= maparray.min()
    return maparray / maparray.max()


def fog(x, severity):
    c = [(1.5, 2), (2., 2), (2.5, 1.7), (2.5, 1.5), (3., 1.4)][severity - 1]
    map_size = 1 << (max(x.shape[:2]) - 1).bit_length()
    x = np.array(x) / 255.
    max_val = x.max()
    x += c[0] * plasma_fractal(map_size, c[1])[:x.shape[0], :x.shape[1]][..., np.newaxis]
    return np.clip(x * max_val / (max_val + c[0]), 0, 1) * 255


def shift(image, dx, dy):
    if dx < 0:
        shifted = np.roll(image, shift=image.shape[1] + dx, axis=1)
        shifted[:, dx:] = shifted[:, dx - 1:dx]
    elif dx > 0:
        shifted = np.roll(image, shift=dx, axis=1)
        shifted[:, :dx] = shifted[:, dx:dx + 1]
    else:
        shifted = image
    if dy < 0:
        shifted = np.roll(shifted, shift=image.shape[0] + dy, axis=0)
        shifted[dy:, :] = shifted[dy - 1:dy, :]
    elif dy > 0:
        shifted = np.roll(shifted, shift=dy, axis=0)
        shifted[:dy, :] = shifted[dy:dy + 1, :]
    return shifted


def motion_blur(x, severity):
    radius, sigma = [(10, 3), (15, 5), (15, 8), (15, 12), (20, 15)][severity - 1]
    angle = np.random.uniform(-45, 45)
    width = 2 * radius + 1
    kernel = np.exp(-np.arange(width) ** 2 / (2 * sigma ** 2))
    kernel /= kernel.sum()
    blurred = np.zeros_like(x, dtype=np.float32)
    for i in range(width):
        dy = -math.ceil(i * math.sin(math.radians(angle)) - 0.5)
        dx = -math.ceil(i * math.cos(math.radians(angle)) - 0.5)
        if abs(dy) >= x.shape[0] or abs(dx) >= x.shape[1]:
            break
        blurred = blurred + kernel[i] * shift(x, dx, dy)
    return np.clip(blurred, 0, 255)


CORRUPTIONS = [gaussian_noise, shot_noise, impulse_noise, motion_blur, fog, brightness, contrast]


def main():
    frame = np.load(sys.argv[1])
    repeats = int(sys.argv[2])
    np.random.seed(0)
    for corruption in CORRUPTIONS:
        best = float('inf')
        for _ in range(repeats):
            start = time.process_time()
            for severity in range(1, 6):
                np.uint8(corruption(frame, severity))
            best = min(best, time.process_time() - start)
        print(f"{corruption.__name__}_ms={best * 1e3:.3f}", flush=True)


if __name__ == '__main__':
    main()
