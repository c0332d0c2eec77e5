"""vita.metrics: counts, micro and macro scores with zero_division, and the PR curve's AP."""
import pytest
import torch

import vita


def test_confusion_counts_and_scores():
    score = torch.tensor([[[0.9, 0.2], [0.6, 0.4]], [[0.1, 0.1], [0.1, 0.1]]])
    target = torch.tensor([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [255.0, 0.0]]])
    m = vita.metrics.confusion()
    m.add(score, target)
    c = m.counts()
    assert (c.tp, c.fp, c.fn, c.tn) == (1, 1, 1, 4)
    micro = m.scores()
    assert (micro.iou, micro.precision, micro.recall) == pytest.approx((1 / 3, 1 / 2, 1 / 2))
    macro_skip = m.scores(average=vita.metrics.average.macro)  # image 2 has no positive: left out
    assert macro_skip.iou == pytest.approx(1 / 3) and macro_skip.images == {"iou": 1, "precision": 1, "recall": 1}
    macro_zero = m.scores(vita.metrics.average.macro, zero_division=vita.metrics.zero_division.zero)
    assert macro_zero.iou == pytest.approx(1 / 6)
    assert m.scores(vita.metrics.average.macro, vita.metrics.zero_division.one).iou == pytest.approx(2 / 3)
    assert [x.tn for x in m.per_image()] == [1, 3]
    assert vita.metrics.binary_counts(tp=8, fp=2, fn=2, tn=88).iou(vita.metrics.zero_division.zero) == 8 / 12


def test_pr_curve_of_a_perfect_score_has_ap_one():
    target = (torch.arange(100.0) % 3 == 0).float().reshape(10, 10)
    curve = vita.metrics.pr_curve(thresholds=11)
    curve.add(target * 0.8 + 0.1, target)
    assert curve.average_precision() == pytest.approx(1.0)
    points = curve.points()
    assert len(points) == 11 and points[0][0] == 0.0 and points[0][2] == 1.0


def test_metric_errors():
    with pytest.raises(vita.ArgumentError, match="zero_division"):
        vita.metrics.binary_counts().iou(vita.metrics.zero_division.skip)
    with pytest.raises(vita.ShapeError, match="'target'"):
        vita.metrics.confusion().add(torch.zeros(4, 4), torch.zeros(4, 5))
    with pytest.raises(vita.ArgumentError, match="'thresholds'"):
        vita.metrics.pr_curve(thresholds=1)
    with pytest.raises(vita.ArgumentError):
        vita.metrics.pr_curve().average_precision()
