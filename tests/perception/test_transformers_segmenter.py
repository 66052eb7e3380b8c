"""The optional transformers backend, with tiny randomly initialised models built from a
config (no weights are downloaded): this proves the loading and the plumbing, not the
quality, of an OWLv2 + SAM pipeline."""

from __future__ import annotations

import string
from pathlib import Path

import pytest

transformers = pytest.importorskip(
    "transformers", reason="the optional transformers backend is not installed (pip install torch transformers)"
)

from leracs.perception.errors import SegmenterError  # noqa: E402
from leracs.perception.segmenter import make_segmenter  # noqa: E402
from leracs.perception.transformers_segmenter import TransformersSegmenter  # noqa: E402
from tests.perception.synthetic import marker_frame  # noqa: E402

LABELS = ['<red_cube(marker_id:"3")>', '<blue_case(marker_id:"1")>', "yellow rectangle"]


def _tiny_tokenizer():  # one token per character, CLIP-style end-of-word marks
    vocab = {"!": 0}
    for c in string.ascii_lowercase + string.digits + "_-:()<>\"'.,":
        vocab.setdefault(c, len(vocab))
        vocab.setdefault(c + "</w>", len(vocab))
    vocab["<|startoftext|>"] = len(vocab)
    vocab["<|endoftext|>"] = len(vocab)
    return transformers.CLIPTokenizer(vocab=vocab, merges=[]), len(vocab)


@pytest.fixture(scope="module")
def tiny_models(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    import torch

    torch.manual_seed(0)
    tokenizer, vocab_size = _tiny_tokenizer()
    owl_config = transformers.Owlv2Config(
        text_config={
            "vocab_size": vocab_size, "hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 1,
            "num_attention_heads": 2, "max_position_embeddings": 16,
            "bos_token_id": vocab_size - 2, "eos_token_id": vocab_size - 1, "pad_token_id": vocab_size - 1,
        },
        vision_config={
            "hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 1, "num_attention_heads": 2,
            "image_size": 64, "patch_size": 16,
        },
        projection_dim=32,
    )
    owl_dir = tmp_path_factory.mktemp("owlv2")
    detector = transformers.Owlv2ForObjectDetection(owl_config)
    # Random box heads give degenerate boxes; zeroed, every patch predicts its own
    # grid cell (the model's box bias), as a trained head roughly would.
    with torch.no_grad():
        detector.box_head.dense2.weight.zero_()
        detector.box_head.dense2.bias.zero_()
    detector.save_pretrained(owl_dir)
    transformers.Owlv2Processor(
        image_processor=transformers.Owlv2ImageProcessor(size={"height": 64, "width": 64}), tokenizer=tokenizer
    ).save_pretrained(owl_dir)
    sam_config = transformers.SamConfig(
        vision_config={
            "hidden_size": 32, "num_hidden_layers": 1, "num_attention_heads": 2, "image_size": 64,
            "patch_size": 16, "output_channels": 16, "mlp_dim": 64, "global_attn_indexes": [0],
            "window_size": 2, "num_pos_feats": 8,
        },
        prompt_encoder_config={"hidden_size": 16, "image_size": 64, "patch_size": 16, "mask_input_channels": 4},
        mask_decoder_config={
            "hidden_size": 16, "mlp_dim": 32, "num_hidden_layers": 1, "num_attention_heads": 2,
            "iou_head_hidden_dim": 16,
        },
    )
    sam_dir = tmp_path_factory.mktemp("sam")
    transformers.SamModel(sam_config).save_pretrained(sam_dir)
    transformers.SamProcessor(
        image_processor=transformers.SamImageProcessor(
            size={"longest_edge": 64}, pad_size={"height": 64, "width": 64},
            mask_size={"longest_edge": 16}, mask_pad_size={"height": 16, "width": 16},
        )
    ).save_pretrained(sam_dir)
    return owl_dir, sam_dir


@pytest.fixture(autouse=True)
def offline(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")


def test_detector_and_sam_give_one_mask_per_label(tiny_models: tuple[Path, Path]) -> None:
    owl_dir, sam_dir = tiny_models
    segmenter = TransformersSegmenter(owl_dir, sam_dir, box_threshold=-1.0)
    frame = marker_frame([(3, (0.5, 0.0, 0.045), 0.0)], width=160, height=120)
    segments = segmenter.segment(frame, LABELS)
    assert segments, "with no threshold every label gets its best box"
    assert len({s.label for s in segments}) == len(segments) <= len(LABELS)
    for seg in segments:
        assert seg.label in LABELS
        assert seg.mask.shape == (120, 160) and seg.mask.dtype == bool
        x0, y0, x1, y1 = seg.box_xyxy
        assert 0 <= x0 <= x1 < 160 and 0 <= y0 <= y1 < 120
        assert 0.0 <= seg.score <= 1.0
    assert segmenter.segment(frame, []) == []


def test_without_sam_the_boxes_are_the_masks(tiny_models: tuple[Path, Path]) -> None:
    owl_dir, _ = tiny_models
    segmenter = make_segmenter("transformers", detector_model=owl_dir, segmenter_model=None, box_threshold=-1.0)
    frame = marker_frame([], width=96, height=64)
    for seg in segmenter.segment(frame, LABELS):
        x0, y0, x1, y1 = seg.box_xyxy
        assert seg.mask.sum() == (x1 - x0 + 1) * (y1 - y0 + 1)


def test_missing_weights_say_where_to_put_them(tmp_path: Path) -> None:
    with pytest.raises(SegmenterError, match="never downloads") as raised:
        TransformersSegmenter("leracs-test/no-such-model", None, cache_dir=tmp_path)
    assert "leracs-test/no-such-model" in str(raised.value)
    with pytest.raises(SegmenterError, match="does not exist"):
        TransformersSegmenter(tmp_path / "missing", None)


def test_cli_detect_with_the_transformers_backend(tiny_models: tuple[Path, Path], tmp_path: Path) -> None:
    import typer
    from typer.testing import CliRunner

    from leracs.cli import perception

    app = typer.Typer()
    perception.register(app)
    owl_dir, sam_dir = tiny_models
    result = CliRunner().invoke(
        app,
        ["detect", "--setting", "simple", "--camera", "top", "--width", "160", "--height", "120",
         "--segmenter", "transformers", "--detector-model", str(owl_dir), "--sam-model", str(sam_dir),
         "--out", str(tmp_path)],
    )
    assert result.exit_code == 0, result.output
    import cv2

    assert cv2.imread(str(tmp_path / "segmented.png")).shape == (120, 160, 3)
