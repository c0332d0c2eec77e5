# A4: SU + GD without the Cross-Modal Transformer: the groups run as two passes of the same transformer
# vita model info --config examples/ablations/a4-su-gd.yaml; the same variant is the built-in preset 'a4-su-gd'.
name: a4-su-gd
encoder: base_plus
image_size: 512
prompt_tokens: 4
semantic_tokens: 3
geometric_tokens: 2
cross_modal: separate
aux_depth: true
aux_depth_channels: 64
fusion: conservative_product
strategy: independent      # PDT = independent over the three perspectives; wta, relaxed_wta, amcl for Fig. 4
tversky_eps: 1.0e-6
perspectives:              # con, neu, agg (Sec. IV-B)
  - {focal_alpha: 0.2, focal_gamma: 2.0, alpha_fp: 3.0, alpha_fn: 0.3, focal_weight: 1.0, tversky_weight: 1.0}
  - {focal_alpha: 0.5, focal_gamma: 2.0, alpha_fp: 1.0, alpha_fn: 1.0, focal_weight: 1.0, tversky_weight: 1.0}
  - {focal_alpha: 0.8, focal_gamma: 2.0, alpha_fp: 0.3, alpha_fn: 3.0, focal_weight: 1.0, tversky_weight: 1.0}
uncertainty: variance
confidence_alpha: 0.7
lambda_geo: 2.0
lambda_slope: 1.0
lambda_elev: 1.0
smooth_l1_beta: 1.0
freeze_encoder: false      # true = SAM2-FZ (head-only training)
dense_embedding: no_mask   # learned = GeNIE's resolution-locked dense embedding
