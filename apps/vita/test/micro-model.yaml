# The micro ViTA model of the end-to-end tests (train_eval.sh, eval_datasets.sh): a Hiera trunk of
# 8 channels and 5 blocks at 64 x 64, a 32-wide CMT; each script appends its `train:` settings.
image_size: 64
trunk: {embed_dim: 8, num_heads: 1, stages: [1, 1, 1, 2], global_att_blocks: [4], window_spec: [4, 2, 2, 1]}
hidden_dim: 32
cmt: {num_heads: 2, mlp_dim: 64}
aux_depth_channels: 8
