"""biped.campaign.store: the results file (a corrupt line named, rows deduplicated)."""

from __future__ import annotations

import pytest
from campaign_doubles import (
    fake_episode,
)

from biped.campaign import (
    RESULTS_FILE,
    CampaignSpec,
    load_results,
    run_campaign,
)
from biped.errors import BipedError


def test_a_corrupt_results_line_is_named(tmp_path):
    spec = CampaignSpec(heights=(0.02,), episodes=2)
    (tmp_path / RESULTS_FILE).write_text("not json\n{}\n")
    with pytest.raises(BipedError, match="line 1 is not JSON"):
        run_campaign(spec, tmp_path, resume=True, episode_fn=fake_episode)
    (tmp_path / RESULTS_FILE).write_text("{}\n")
    with pytest.raises(BipedError, match="line 1 is not a results row"):
        load_results(tmp_path / RESULTS_FILE)


def test_written_rows_are_deduplicated(tmp_path):
    from biped.campaign.store import ResultsWriter

    row = {"key": "k", "terrain": "flat", "height_m": 0.0, "landing": "pi", "feet": "pcfs"}
    row |= {"noise": 0.0, "seed": 0, "success": True}
    writer = ResultsWriter(tmp_path / RESULTS_FILE)
    assert writer.append(row) and not writer.append(dict(row))
    writer.close()
    writer = ResultsWriter(tmp_path / RESULTS_FILE)
    assert not writer.append(row) and len(writer.rows) == 1
    writer.close()
    assert len((tmp_path / RESULTS_FILE).read_text().splitlines()) == 1
