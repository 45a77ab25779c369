"""Campaigns: many closed-loop runs of a task with random blocks, model mismatch and sensor
noise, on dask.distributed, and their aggregate (issue 11 §2, docs/campaigns.md).

- :mod:`eventplan.campaign.draw`: what run *i* of a campaign is (pure, reproducible);
- :mod:`eventplan.campaign.execute`: the runs as dask tasks, streamed as they finish;
- :mod:`eventplan.campaign.aggregate`: success rates, force ratios, latencies, worst cases;
- :mod:`eventplan.campaign.plots`: the aggregate's figures.
"""
