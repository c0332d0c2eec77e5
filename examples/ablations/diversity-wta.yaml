# Fig. 4's WTA baseline for `vita diversity`: three semantic tokens, each trained with the same
# loss (SAM2's mask loss, 20 · focal(α 0.25, γ 2) + Dice, as GeNIE's single token), reduced by
# winner-takes-all (only the best token of each image gets the gradient)
# instead of PDT's three perspectives. Layer it over the A2 preset and the main job's scale:
#   vita train --config a2-su-cpu --config examples/ablations/synthetic-cpu.yaml \
#              --config examples/ablations/diversity-wta.yaml --data D --out RUN
strategy: wta
tversky_eps: 0.5
perspectives:
  0: {focal_alpha: 0.25, focal_gamma: 2, alpha_fp: 0.5, alpha_fn: 0.5, focal_weight: 20, tversky_weight: 1}
  1: {focal_alpha: 0.25, focal_gamma: 2, alpha_fp: 0.5, alpha_fn: 0.5, focal_weight: 20, tversky_weight: 1}
  2: {focal_alpha: 0.25, focal_gamma: 2, alpha_fp: 0.5, alpha_fn: 0.5, focal_weight: 20, tversky_weight: 1}
