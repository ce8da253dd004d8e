"""Bad campaign files: one clear error naming the key and the file, before any run."""

from __future__ import annotations

import pytest

from pumaftc import campaign
from pumaftc.campaign import file as campaign_file

BAD = [
    ('[axes]\n"plant.fault.amplitud" = [1.0]\n', "axes.plant.fault.amplitud", "did you mean"),
    ('[axes]\n"controller.mode" = []\n', "axes.controller.mode", "at least one value"),
    ('[axes]\n"controller.mode" = ["pid"]\n[search]\nrange = [5.0, 1.0]\n', "search.range", "reversed"),
    ('[axes]\n"controller.mode" = ["pid"]\n[search]\nrange = [1.0, 1.0]\n', "search.range", "empty"),
    ('[axes]\n"controller.mode" = ["pid"]\n[criterion]\nmax_error = nan\n', "criterion.max_error", "finite"),
    ('[axes]\n"controller.mode" = ["pid"]\n[criterion]\nrecovery_time = -2.0\n', "criterion.recovery_time", "> 0"),
    ('[axes]\n"controller.mode" = ["pid"]\n[search]\nresolution = 0\n', "search.resolution", "> 0"),
    ('[axes]\n"controller.mode" = ["pidd"]\n', "axes.controller.mode", "not one of"),
    ('[axes]\n"controller.mode" = ["pid"]\n[criterion]\nmax_err = 1.0\n', "criterion.max_err", "unknown"),
    ('[campaign]\nmode = "envelop"\n[axes]\n"controller.mode" = ["pid"]\n', "campaign.mode", "must be one of"),
    ('[axes]\n"plant.payload" = [-1.0]\n', "axes.plant.payload", "minimum"),
    ('[axes]\n"controller.mode" = ["pid"]\n[serch]\nprobe = 3\n', "campaign file.serch", "unknown key"),
]


@pytest.mark.parametrize("text,key,what", BAD, ids=[b[1] + "-" + b[2] for b in BAD])
def test_a_bad_campaign_file_is_one_clear_error_before_any_run(built, tmp_path, capsys, text, key, what):
    plant, controller = built
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(campaign_file.CampaignError) as e:
        campaign_file.load(f, plant, controller)
    assert str(f) in str(e.value) and key in str(e.value) and what in str(e.value), str(e.value)
    assert campaign.main([str(f), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert key in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # nothing ran, nothing was written
