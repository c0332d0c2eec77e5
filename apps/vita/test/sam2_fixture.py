#!/usr/bin/python3
"""Writes the inputs of the `vita sam2` end-to-end test (sam2_cli.sh) into OUT:

- sam2_tiny.pt: an official-style checkpoint, {"model": state_dict}, saved by this machine's
  torch. The weights are those of the SAM2 golden data (tests/data/sam2, an embed_dim 8 Hiera,
  32-channel neck and decoder) except the two-way transformer's MLPs and the IoU head, which an
  official config cannot shrink (SAM2Base builds them with mlp_dim 2048 and 256 hidden units):
  those are drawn from N(0, 1/fan_in) with a fixed seed. Two video-only tensors are added, as in
  an official file, for the loader to skip.
- sam2_tiny.yaml: the official-style config of that model at 128 x 128.
- image.png: a 128 x 128 RGB image (smooth gradients, a bright disc), written with zlib.

Usage: sam2_fixture.py OUT GOLDEN_DIR (exit status 77 when torch cannot be imported)
"""
import collections
import math
import struct
import sys
import zlib

try:
    import torch
except ImportError:
    print("sam2_fixture.py: this python3 cannot import torch", file=sys.stderr)
    sys.exit(77)

MLP_DIM = 2048  # SAM2Base's TwoWayTransformer(mlp_dim=2048)
IOU_HIDDEN = 256  # SAM2Base's MaskDecoder(iou_head_hidden_dim=256)
SIZE = 128

YAML = """# The SAM2 golden model (tests/data/sam2/README.md) as an official config; written by sam2_fixture.py
model:
  _target_: sam2.modeling.sam2_base.SAM2Base
  image_encoder:
    _target_: sam2.modeling.backbones.image_encoder.ImageEncoder
    scalp: 1
    trunk:
      _target_: sam2.modeling.backbones.hieradet.Hiera
      embed_dim: 8
      num_heads: 2
      stages: [1, 2, 3, 2]
      global_att_blocks: [4]
      window_pos_embed_bkg_spatial_size: [7, 7]
      window_spec: [8, 4, 6, 3]
    neck:
      _target_: sam2.modeling.backbones.image_encoder.FpnNeck
      position_encoding:
        _target_: sam2.modeling.position_encoding.PositionEmbeddingSine
        num_pos_feats: 32
        normalize: true
        scale: null
        temperature: 10000
      d_model: 32
      backbone_channel_list: [64, 32, 16, 8]
      fpn_top_down_levels: [2, 3]
      fpn_interp_model: nearest
  image_size: %d
  use_high_res_features_in_sam: true
  directly_add_no_mem_embed: true
  pred_obj_scores: true
  pred_obj_scores_mlp: true
  use_multimask_token_for_obj_ptr: true
  iou_prediction_use_sigmoid: true
  no_obj_embed_spatial: true
  sam_mask_decoder_extra_args:
    dynamic_multimask_via_stability: true
    dynamic_multimask_stability_delta: 0.05
    dynamic_multimask_stability_thresh: 0.98
""" % SIZE


def golden_state_dict(golden_dir):
    with open(golden_dir + "/golden.bin", "rb") as f:
        data = torch.frombuffer(bytearray(f.read()), dtype=torch.float32)
    state = collections.OrderedDict()
    with open(golden_dir + "/golden_index.txt") as f:
        for line in f:
            name, offset, rank, *shape = line.split()
            if not name.startswith("model."):
                continue
            shape = [int(s) for s in shape[: int(rank)]]
            n = math.prod(shape)
            state[name[len("model."):]] = data[int(offset): int(offset) + n].reshape(shape).clone()
    return state


def widen_decoder(state, generator):
    """Replaces the transformer MLPs and the IoU head by random ones of the official widths."""
    def draw(*shape):
        fan_in = shape[-1] if len(shape) > 1 else 1
        return torch.randn(*shape, generator=generator) / math.sqrt(fan_in) if len(shape) > 1 \
            else 0.1 * torch.randn(*shape, generator=generator)

    d = 32
    for layer in (0, 1):
        p = "sam_mask_decoder.transformer.layers.%d.mlp.layers." % layer
        state[p + "0.weight"], state[p + "0.bias"] = draw(MLP_DIM, d), draw(MLP_DIM)
        state[p + "1.weight"], state[p + "1.bias"] = draw(d, MLP_DIM), draw(d)
    p = "sam_mask_decoder.iou_prediction_head.layers."
    state[p + "0.weight"], state[p + "0.bias"] = draw(IOU_HIDDEN, d), draw(IOU_HIDDEN)
    state[p + "1.weight"], state[p + "1.bias"] = draw(IOU_HIDDEN, IOU_HIDDEN), draw(IOU_HIDDEN)
    state[p + "2.weight"], state[p + "2.bias"] = draw(4, IOU_HIDDEN), draw(4)


def write_png(path, rows):
    """An 8-bit RGB PNG of `rows` (lists of (r, g, b)), filter type 0."""
    height, width = len(rows), len(rows[0])
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw)))
        f.write(chunk(b"IEND", b""))


def image_rows():
    rows = []
    for y in range(SIZE):
        row = []
        for x in range(SIZE):
            disc = (x - 40) ** 2 + (y - 70) ** 2 < 20 ** 2
            r = 230 if disc else (2 * x) % 256
            g = 200 if disc else (y * 3 + x) % 256
            b = 40 if disc else (255 - 2 * y) % 256  # the channels differ: a BGR/RGB swap shows
            row.append((r, g, b))
        rows.append(row)
    return rows


def main():
    out, golden_dir = sys.argv[1], sys.argv[2]
    generator = torch.Generator().manual_seed(2024)
    state = golden_state_dict(golden_dir)
    widen_decoder(state, generator)
    state["maskmem_tpos_enc"] = torch.randn(7, 1, 1, 64, generator=generator)  # video-only: skipped
    state["memory_encoder.out_proj.weight"] = torch.randn(64, 32, 1, 1, generator=generator)
    torch.save({"model": state}, out + "/sam2_tiny.pt")
    with open(out + "/sam2_tiny.yaml", "w") as f:
        f.write(YAML)
    write_png(out + "/image.png", image_rows())


if __name__ == "__main__":
    main()
