"""vita.data: the dataset readers of vita::data as indexable datasets of numpy arrays.

`vita.data.open(kind, root, split, **options)` opens one of the published layouts; the result
has `len()` and `[i]` (a dict of numpy arrays), so it is a map-style torch.utils.data.Dataset:

>>> loader = torch.utils.data.DataLoader(vita.data.open("synth", "out/synth", "train"), batch_size=4)
"""
from ._vita import _data

dataset = _data.dataset
synth_label = _data.synth_label
open_synth, open_goose, open_orfd = _data.open_synth, _data.open_goose, _data.open_orfd
open_cityscapes, open_acdc = _data.open_cityscapes, _data.open_acdc

_READERS = {"synth": open_synth, "goose": open_goose, "orfd": open_orfd, "cityscapes": open_cityscapes,
            "acdc": open_acdc}


def open(kind, root, split, **options):  # noqa: A001  (vita.data.open, as the issue names it)
    """Opens `split` of the dataset of `kind` (synth, goose, orfd, cityscapes, acdc) at `root`.

    `options` go to the reader: `label` (synth), `remap` (goose, required), `depth_scale` (orfd),
    `condition` (acdc).
    """
    try:
        reader = _READERS[kind]
    except KeyError:
        raise ValueError(f"argument 'kind' is {kind!r}; expected one of {', '.join(_READERS)}") from None
    if kind == "acdc":
        return reader(str(root), options.pop("condition"), split, **options)
    return reader(str(root), split, **options)
