# A3: + geometric distillation (one mask token, 2 geometric tokens, aux depth head), T = P·(1 − (R_s + R_e)/2)
# vita model info --config examples/ablations/a3-gd.yaml; the same variant is the built-in preset 'a3-gd'.
name: a3-gd
encoder: base_plus
image_size: 512
prompt_tokens: 4
semantic_tokens: 1
geometric_tokens: 2
cross_modal: separate   # no CMT in A3 (Table III): the geometric tokens run in their own pass
aux_depth: true
aux_depth_channels: 64
fusion: conservative_product
strategy: independent
tversky_eps: 0.5           # Dice with SAM2's +1 smoothing
perspectives:              # SAM2's mask loss: focal (0.25, 2) x 20 + Dice x 1
  - {focal_alpha: 0.25, focal_gamma: 2.0, alpha_fp: 0.5, alpha_fn: 0.5, focal_weight: 20.0, tversky_weight: 1.0}
uncertainty: variance
confidence_alpha: 0.7
lambda_geo: 2.0
lambda_slope: 1.0
lambda_elev: 1.0
smooth_l1_beta: 1.0
freeze_encoder: false      # true = SAM2-FZ (head-only training)
dense_embedding: no_mask   # learned = GeNIE's resolution-locked dense embedding
