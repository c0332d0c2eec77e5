# The scale of the main job (scripts/demo.sh): layered over each -cpu preset,
#   vita train --config a5-vita-cpu --config examples/ablations/synthetic-cpu.yaml --data D --out RUN
# A Hiera trunk smaller than SAM2-T (48 channels, 5 blocks) and a 128-wide CMT at 128 x 128, trained
# from random initialisation (no weights can be downloaded where the demo runs), so that each of
# A1-A5 trains in about a minute on two CPU cores. The same file for every variant: nothing here
# is tuned per variant.
image_size: 128
trunk:
  embed_dim: 48
  num_heads: 1
  stages: [1, 1, 2, 1]
  global_att_blocks: [3]
  window_spec: [8, 4, 14, 7]
hidden_dim: 128
cmt:
  depth: 2
  num_heads: 4
  mlp_dim: 512
aux_depth_channels: 32
train:
  epochs: 10
  batch_size: 4
  # From random initialisation the paper's fine-tuning rates (1e-5 / 5e-6 / 5e-4) would barely
  # move the weights in 300 steps; one rate for every component, the geometric branch as fast.
  lr:
    encoder: 1.0e-3
    decoder: 1.0e-3
    geometric: 1.0e-3
  weight_decay: 0.01
  grad_clip: 1.0
  warmup_steps: 20
  final_lr_ratio: 0.05
  log_every: 30
