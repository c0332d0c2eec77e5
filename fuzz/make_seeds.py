#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets: make_seeds.py <out folder> -> <out>/<target>/<seed>.

Standard library only. The seeds are the kinds of file the tests make and read: .npy arrays
(as tests/io/test_npy.cpp and vita pseudo-labels write them), PNG images and labels (8/16-bit,
grey and RGB, as vita synth writes them), the torch.save fixtures of tests/data/checkpoint/ and
their data.pkl, the YAML configs of examples/ablations/ and a SAM2 config like the one
apps/vita/test/usage_errors.sh writes, and the JSON files of vita/data/ (class maps, remaps,
synth manifest, pseudo-label cache settings). Every seed is under 10 KB.
"""
import io
import os
import shutil
import struct
import sys
import zipfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def npy(descr, shape, payload, version=1):
    dims = ",".join(str(d) for d in shape) + ("," if len(shape) == 1 else "")
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (descr, dims)
    pre = 10 if version == 1 else 12
    header += " " * ((64 - (pre + len(header) + 1) % 64) % 64) + "\n"
    size = struct.pack("<H", len(header)) if version == 1 else struct.pack("<I", len(header))
    return b"\x93NUMPY" + bytes([version, 0]) + size + header.encode("latin1") + payload


def png(width, height, channels, bits, pixels):
    """pixels: a flat list of sample values, row-major."""
    colour = {1: 0, 3: 2, 4: 6}[channels]
    fmt = ">%d%s" % (width * channels, "H" if bits == 16 else "B")
    raw = b"".join(b"\x00" + struct.pack(fmt, *pixels[r * width * channels:(r + 1) * width * channels])
                   for r in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", width, height, bits, colour, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def seeds_npy():
    floats = struct.pack("<6f", 0.5, 1.0, 1.5, float("nan"), 2.0, 3.0)
    return {
        "f4_2x3.npy": npy("<f4", (2, 3), floats),
        "f8_3.npy": npy("<f8", (3,), struct.pack("<3d", 1.0, -2.0, 1e300)),
        "i8_2x2.npy": npy("<i8", (2, 2), struct.pack("<4q", 0, 1, 255, -1)),
        "i4_1x4.npy": npy("<i4", (1, 4), struct.pack("<4i", 0, 1, 2, 3)),
        "u1_4x4.npy": npy("|u1", (4, 4), bytes(range(16))),
        "u2_2x2.npy": npy("<u2", (2, 2), struct.pack("<4H", 0, 1000, 65535, 7)),
        "b1_2.npy": npy("|b1", (2,), b"\x00\x01"),
        "i2_scalar.npy": npy("<i2", (), struct.pack("<h", -3)),
        "empty_0x3.npy": npy("<f4", (0, 3), b""),
        "v2_f4_2x2.npy": npy("<f4", (2, 2), struct.pack("<4f", 1, 2, 3, 4), version=2),
        "v3_u1_3.npy": npy("|u1", (3,), b"\x01\x02\x03", version=3),
    }


def seeds_image():
    out = {
        "grey8_4x3.png": png(4, 3, 1, 8, [0, 1, 2, 3, 1, 1, 0, 255, 3, 3, 1, 0]),
        "grey16_3x2.png": png(3, 2, 1, 16, [0, 1000, 2000, 65535, 1, 0]),
        "rgb8_2x2.png": png(2, 2, 3, 8, [255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30]),
        "rgba8_1x1.png": png(1, 1, 4, 8, [1, 2, 3, 4]),
        "rgb16_1x2.png": png(1, 2, 3, 16, [1, 2, 3, 65535, 0, 7]),
    }
    out.update({k: v for k, v in seeds_npy().items() if k in ("f4_2x3.npy", "i8_2x2.npy", "f8_3.npy")})
    return out


def seeds_data_json():
    with open(os.path.join(ROOT, "data", "remaps", "goose_traversable.json"), "rb") as f:
        goose = f.read()
    return {
        "remap_goose.json": goose,
        "remap_small.json": b'{"name": "small", "classes": {"road": 1, "sky": 255, "tree": 0}}',
        "class_map_ids.json": b'{"0": 0, "3": 1, "13": 255}',
        "class_map_synth.json": b'{"classes": [{"id": 0, "name": "void"}, {"id": 1, "name": "grass"}, '
                                b'{"id": 2, "name": "rock"}], "traversable": [1]}',
        "class_table.csv": b'id,name,colour\n0,void,"0,0,0"\n1,road,"128,64,128"\n2,"tree, tall",x\n',
        "manifest.json": b'{"scenes": [{"split": "train", "seed": 1}, {"split": "val"}, {"split": "test-desert"}]}',
        "settings.json": b'{"depth_kind": "depth", "traversable_mask": "label == 1", "format": "npy", "labeler": '
                         b'{"projection": {"kind": "pseudo_3d", "coordinates": "unit"}, "plane_fit": {"kind": '
                         b'"irls", "iterations": 10, "delta": 0.05}, "scale": "median", "border": "one_sided", '
                         b'"occlusion": "one_sided", "edge_ratio": 4.0, "beta": 1.0, "fallback": null}, '
                         b'"vita_version": "0.1.0"}',
    }


def checkpoint_files():
    folder = os.path.join(ROOT, "tests", "data", "checkpoint")
    return {name: os.path.join(folder, name) for name in sorted(os.listdir(folder)) if name.endswith(".pt")}


def seeds_checkpoint():
    out = {}
    for name, path in checkpoint_files().items():
        with open(path, "rb") as f:
            out[name] = f.read()
    # an empty archive and one whose data.pkl is a bare int
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        z.writestr("archive/data.pkl", b"\x80\x02K\x07.")
        z.writestr("archive/version", b"3\n")
    out["int.pt"] = buf.getvalue()
    return out


def seeds_unpickler():
    out = {}
    for name, path in checkpoint_files().items():
        try:
            with zipfile.ZipFile(path) as z:
                for record in z.namelist():
                    if record.endswith("/data.pkl"):
                        out[name[:-3] + ".pkl"] = z.read(record)
        except zipfile.BadZipFile:  # legacy.pt: a bare pickle
            with open(path, "rb") as f:
                out[name[:-3] + ".pkl"] = f.read()
    out["list_dict.pkl"] = b"\x80\x02]q\x00(K\x01}q\x01X\x01\x00\x00\x00aq\x02G?\xf0\x00\x00\x00\x00\x00\x00se."
    return out


SAM2_YAML = b"""model:
  _target_: sam2.modeling.sam2_base.SAM2Base
  image_encoder:
    _target_: sam2.modeling.backbones.image_encoder.ImageEncoder
    scalp: 1
    trunk:
      _target_: sam2.modeling.backbones.hieradet.Hiera
      embed_dim: 112
      num_heads: 2
      stages: [2, 3, 16, 3]
      global_att_blocks: [12, 16, 20]
      window_pos_embed_bkg_spatial_size: [14, 14]
      window_spec: [8, 4, 14, 7]
    neck:
      _target_: sam2.modeling.backbones.image_encoder.FpnNeck
      position_encoding:
        _target_: sam2.modeling.position_encoding.PositionEmbeddingSine
        num_pos_feats: 256
        normalize: true
        scale: null
        temperature: 10000
      d_model: 256
      backbone_channel_list: [896, 448, 224, 112]
      fpn_top_down_levels: [2, 3]
      fpn_interp_model: nearest
  num_maskmem: 7
  image_size: 1024
  sigmoid_scale_for_mem_enc: 20.0
  sigmoid_bias_for_mem_enc: -10.0
  use_mask_input_as_output_without_sam: true
  directly_add_no_mem_embed: true
  no_obj_embed_spatial: true
  use_high_res_features_in_sam: true
  multimask_output_in_sam: true
  iou_prediction_use_sigmoid: true
  pred_obj_scores: true
  pred_obj_scores_mlp: true
  fixed_no_obj_ptr: true
  compile_image_encoder: false
"""


def seeds_model_config():
    folder = os.path.join(ROOT, "examples", "ablations")
    out = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".yaml"):
            with open(os.path.join(folder, name), "rb") as f:
                out[name] = f.read()
    out["perspectives.yaml"] = (b"preset: a5-vita-cpu\nname: p\nperspectives:\n  - {focal_alpha: 0.25, focal_gamma: 2}\n"
                                b"  - {alpha_fp: 0.7, alpha_fn: 0.3}\nstrategy: relaxed_wta\nrelaxed_epsilon: 0.05\n")
    return out


def seeds_sam2_config():
    return {"bplus.yaml": SAM2_YAML,
            "small.yaml": SAM2_YAML.replace(b"embed_dim: 112", b"embed_dim: 96").replace(b"num_heads: 2", b"num_heads: 1")}


TARGETS = {
    "fuzz_npy": seeds_npy,
    "fuzz_image": seeds_image,
    "fuzz_data_json": seeds_data_json,
    "fuzz_checkpoint": seeds_checkpoint,
    "fuzz_unpickler": seeds_unpickler,
    "fuzz_model_config": seeds_model_config,
    "fuzz_sam2_config": seeds_sam2_config,
}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_seeds.py <out folder>")
    for target, make in TARGETS.items():
        folder = os.path.join(sys.argv[1], target)
        shutil.rmtree(folder, ignore_errors=True)
        os.makedirs(folder)
        for name, data in make().items():
            assert len(data) < 10240, (target, name, len(data))
            with open(os.path.join(folder, name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
