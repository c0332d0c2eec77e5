"""Writes the checkpoint test fixtures with Python's torch.save (see README.md).

Usage: python3 make_fixtures.py OUTPUT_DIR
"""
import collections
import os
import sys

import torch

out = sys.argv[1]

base = torch.arange(12, dtype=torch.float32).reshape(3, 4)
model = collections.OrderedDict([
    ("f32", torch.arange(6, dtype=torch.float32).reshape(2, 3) / 2),
    ("f16", torch.tensor([1.5, -2.0, 0.25, 1024.0], dtype=torch.float16)),
    ("bf16", torch.tensor([1.0, -0.5, 3.0], dtype=torch.bfloat16)),
    ("f64", torch.tensor([0.1, -1e300], dtype=torch.float64)),
    ("i64", torch.tensor([-1, 2**40, 3], dtype=torch.int64)),
    ("i32", torch.tensor([-7, 7], dtype=torch.int32)),
    ("u8", torch.tensor([0, 255], dtype=torch.uint8)),
    ("bool", torch.tensor([True, False, True])),
    ("scalar", torch.tensor(3.25)),
    ("empty", torch.zeros(0, 3)),
    ("base", base),                       # these three share one storage
    ("transposed", base.t()),             # strides (1, 4)
    ("offset", base.view(-1)[5:9]),       # storage offset 5
])
torch.save({
    "model": model,
    "epoch": 7,
    "param": torch.nn.Parameter(torch.ones(2)),
    "meta": {"name": "fixture", "lr": 0.5, "big": 2**40, "neg": -300000,
             "flags": [True, False, None], "pair": (1, 2), "nested": {"x": 1}},
}, os.path.join(out, "tensors.pt"))

net = torch.nn.Sequential(torch.nn.Linear(3, 2), torch.nn.BatchNorm1d(2))
with torch.no_grad():
    for i, t in enumerate(net.state_dict().values()):
        t.copy_(torch.arange(t.numel()).reshape(t.shape) + 10 * i)
torch.save(net.state_dict(), os.path.join(out, "module.pt"))     # a bare OrderedDict with _metadata

torch.save({"model": {"w": torch.arange(4.0)}, "long": "x" * 300}, os.path.join(out, "protocol4.pt"), pickle_protocol=4)
torch.save({"model": {"w": torch.arange(4.0)}}, os.path.join(out, "legacy.pt"), _use_new_zipfile_serialization=False)
