#!/usr/bin/env python3
"""A plain PyTorch training loop that uses vita's PDT loss, WTA strategy, geometric pseudo-labels
and fusion inside an ordinary torch model (docs/python.md).

The data are scenes of vita's synthetic world; the geometric targets are vita's pseudo-labels of
the simulated depth teacher. The model is a small convolutional network with K = 3 semantic
hypothesis maps and 2 geometric risk maps; inference fuses them with vita.postprocess.

    PYTHONPATH=build/release/python python3 examples/python/train_pdt.py --steps 30
"""
import argparse

import numpy as np
import torch

import vita


def scenes(count, size):
    """(images (N, 3, H, W), traversable (N, H, W), slope and elevation risk (N, 2, H, W), valid (N, H, W))."""
    images, labels, risks, valid = [], [], [], []
    for seed in range(count):
        s = vita.synth.scene(seed, biome=vita.synth.biome.forest, size=size)
        depth = np.nan_to_num(s["teacher_inverse_depth"], nan=0.0)
        g = vita.geometry.pseudo_labels(depth, s["traversable"], fallback=True)
        images.append(torch.from_numpy(s["rgb"]).permute(2, 0, 1).float() / 255)
        labels.append(torch.from_numpy(s["traversable"]).float())
        risks.append(torch.from_numpy(np.stack([g["slope"], g["elevation"]])))
        valid.append(torch.from_numpy(g["valid"]))
    return torch.stack(images), torch.stack(labels), torch.stack(risks), torch.stack(valid)


class Net(torch.nn.Module):
    def __init__(self, hypotheses=3):
        super().__init__()
        self.body = torch.nn.Sequential(torch.nn.Conv2d(3, 16, 3, padding=1), torch.nn.ReLU(),
                                        torch.nn.Conv2d(16, 16, 3, padding=1), torch.nn.ReLU())
        self.semantic = torch.nn.Conv2d(16, hypotheses, 1)
        self.geometric = torch.nn.Conv2d(16, 2, 1)

    def forward(self, x):
        f = self.body(x)
        return self.semantic(f), self.geometric(f)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--scenes", type=int, default=4)
    parser.add_argument("--size", type=int, default=64)
    args = parser.parse_args()
    torch.manual_seed(0)
    images, labels, risks, valid = scenes(args.scenes, args.size)
    net = Net()
    optimiser = torch.optim.AdamW(net.parameters(), lr=3e-3)
    strategy, pdt, smooth_l1 = vita.strategy.wta(), vita.loss.pdt(), vita.loss.smooth_l1()
    first = last = None
    for step in range(args.steps):
        optimiser.zero_grad()
        semantic, geometric = net(images)
        loss = strategy(pdt, semantic, labels) + smooth_l1(torch.sigmoid(geometric), risks, valid)
        loss.backward()
        optimiser.step()
        first = loss.item() if first is None else first
        last = loss.item()
        if step % 10 == 0 or step == args.steps - 1:
            print(f"step {step:3d}  loss {last:.4f}")
    with torch.no_grad():
        semantic, geometric = net(images[:1])
    out = vita.postprocess(semantic[0], geometric[0], fusion=vita.fusion.conservative_product())
    print(f"loss {first:.4f} -> {last:.4f}; postprocess path '{out.path}', mean T {out.traversability.mean():.3f}")


if __name__ == "__main__":
    main()
