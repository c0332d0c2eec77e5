# The scale of the main job (scripts/demo.sh): layered over each -cpu preset,
#   vita train --config a5-vita-cpu --config examples/ablations/synthetic-cpu.yaml --init FOUNDATION/sam2.pt --data D --out RUN
# The model is the foundation's (examples/ablations/sam2-micro.yaml, pretrained by `vita sam2
# pretrain`): a Hiera trunk smaller than SAM2-T (48 channels, 5 blocks), width 128, at 128 x 128,
# and the decoder that SAM2 builds on that width (2 layers, 8 heads, MLP 2048), so that every
# variant starts from the same pretrained encoder and decoder, as the paper's start from SAM2.
# The same file for every variant: nothing here is tuned per variant.
image_size: 128
trunk:
  embed_dim: 48
  num_heads: 1
  stages: [1, 1, 2, 1]
  global_att_blocks: [3]
  window_spec: [8, 4, 14, 7]
  pos_embed_size: [7, 7]
hidden_dim: 128
cmt:
  depth: 2
  num_heads: 8
  mlp_dim: 2048
aux_depth_channels: 32
train:
  epochs: 10
  batch_size: 4
  # The paper's component rates (Sec. IV-B: encoder 1e-5, decoder 5e-6, geometric branch 5e-4,
  # i.e. 2 : 1 : 100) scaled by one factor for 300 steps of a small model: chosen on A1 alone
  # (docs/ablations.md, "The benchmark's regime"), the geometric rate then follows by the ratio.
  lr:
    encoder: 2.0e-4
    decoder: 1.0e-4
    geometric: 1.0e-2
  weight_decay: 0.01
  grad_clip: 1.0
  warmup_steps: 20
  final_lr_ratio: 0.05
  log_every: 30
