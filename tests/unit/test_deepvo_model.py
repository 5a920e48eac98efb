"""DeepVO model: shapes at the CPU and the paper's sizes, parameters, FlowNetS weight loading."""
from __future__ import annotations

import pytest
import torch

from vo.deepvo.errors import VOError
from vo.deepvo.model import DeepVO, ModelConfig, count_parameters, load_flownet


def test_cpu_size_shapes():
    torch.manual_seed(0)
    m = DeepVO(ModelConfig(64, 192, 256))
    assert m.cfg.encoder_shape() == (1024, 1, 3) and m.feat_dim == 3072
    p = count_parameters(m)
    assert p["encoder"] == 14_616_320 and p["lstm"] == 3_936_256      # FlowNetS widths, LSTM(3072 -> 256) x 2
    m.eval()
    with torch.no_grad():
        y = m(torch.randn(2, 5, 3, 64, 192))
    assert y.shape == (2, 4, 6)


def test_bidirectional_and_thin_encoder():
    m = DeepVO(ModelConfig(64, 96, 32, bidirectional=True, channels_scale=0.125))
    assert m.head.in_features == 64
    y, (h, c) = m(torch.randn(1, 3, 3, 64, 96), return_state=True)
    assert y.shape == (1, 2, 6) and h.shape == (4, 1, 32)
    with pytest.raises(ValueError, match="expects"):
        m(torch.randn(1, 3, 3, 64, 64))


def test_paper_size_constructs_and_runs():
    # the paper's 184x608 / LSTM 1000 (149.5 M parameters): built and run on the meta device, which checks
    # every shape without allocating 600 MB or spending CPU seconds on a real forward
    with torch.device("meta"):
        m = DeepVO(ModelConfig(184, 608, 1000))
        assert m.cfg.encoder_shape() == (1024, 3, 10) and m.feat_dim == 30720
        p = count_parameters(m)
        assert p["lstm"] == 134_896_000 and abs(p["total"] - 149.52e6) < 0.01e6
        m.eval()
        y = m(torch.randn(2, 3, 3, 184, 608))
    assert y.shape == (2, 2, 6)


def test_flownet_weights_load_by_key(tmp_path):
    src = DeepVO(ModelConfig(64, 64, 16))
    sd = {k: v.clone() for k, v in src.state_dict().items() if k.startswith("conv")}
    sd["conv6_1.0.weight"] = torch.zeros(1)            # FlowNetS has more layers; they are ignored
    torch.save({"state_dict": sd}, tmp_path / "flownets.pth.tar")
    dst = DeepVO(ModelConfig(64, 64, 16))
    assert load_flownet(dst, str(tmp_path / "flownets.pth.tar")) == len([k for k in src.state_dict() if k.startswith("conv")])
    assert torch.equal(dst.conv1[0].weight, src.conv1[0].weight)
    with pytest.raises(VOError, match="channels_scale"):
        load_flownet(DeepVO(ModelConfig(64, 64, 16, channels_scale=0.5)), str(tmp_path / "flownets.pth.tar"))
    (tmp_path / "junk").write_text("no")
    with pytest.raises(VOError, match="not readable"):
        load_flownet(dst, str(tmp_path / "junk"))
