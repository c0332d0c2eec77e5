"""Shared fixtures of the Python tests: seeded inputs of the losses and strategies."""
import pytest
import torch


@pytest.fixture
def inputs():
    """inputs(b, k, h, w, dtype) -> (logits (B, K, H, W), binary target (B, H, W)), seeded."""
    generator = torch.Generator().manual_seed(28)

    def make(b=2, k=3, h=6, w=5, dtype=torch.float64):
        logits = torch.randn(b, k, h, w, generator=generator, dtype=dtype) * 2
        target = (torch.rand(b, h, w, generator=generator) > 0.5).to(dtype)
        return logits, target

    return make
