"""Stability analysis of the time-based (eq. 5) and non-time-based (eq. 6-7) control laws.

Topic modules: :mod:`.continuous` (eq. 5 in continuous time), :mod:`.sampled` (eq. 5
sampled with hold and delay: eigenvalues, symbolic Schur-Cohn, margins),
:mod:`.path_tracking` (eq. 6-7 along the path: k_v condition, goal, Lyapunov region),
:mod:`.stall` (blocked-arm forces), :mod:`.payload_error` (the payload mass errors a
motion starts with), :mod:`.synchronised` (SPEC §2.4), :mod:`.simulate`
(sampled simulations for the checks), :mod:`.report` (everything for one gain set) and
:mod:`.status` (the result enums). The profile, the common reference and the control laws
are trajgen's (``trajgen.profile``, ``trajgen.sync``, ``trajgen.control``); the command is
``eventplan stability``. See docs/stability.md.
"""

from verification.stability.continuous import ContinuousAnalysis, analyse_continuous
from verification.stability.errors import (
    GainSelectionError,
    InvalidParameterError,
    StabilityError,
)
from verification.stability.path_tracking import (
    EventBasedAnalysis,
    GoalAnalysis,
    LyapunovCertificate,
    analyse_event_based,
    goal_linearisation,
    kv_min,
    lyapunov_certificate,
)
from verification.stability.payload_error import PayloadStartRange, payload_start_range
from verification.stability.report import (
    DEFAULTS,
    SYNC_DEFAULTS,
    GainChoice,
    StabilityReport,
    analyse,
    recommend_gains,
)
from verification.stability.sampled import (
    SampledAnalysis,
    analyse_sampled,
    gain_interval,
    is_stable_eigen,
    is_stable_jury,
    jury_conditions,
)
from verification.stability.stall import stall_force_event_based, stall_force_time_based
from verification.stability.status import Region, RunStatus, Stability, StallStatus, SyncStatus
from verification.stability.synchronised import simulate_synchronised

__all__ = [
    "DEFAULTS",
    "SYNC_DEFAULTS",
    "GainChoice",
    "ContinuousAnalysis",
    "EventBasedAnalysis",
    "GainSelectionError",
    "GoalAnalysis",
    "InvalidParameterError",
    "LyapunovCertificate",
    "PayloadStartRange",
    "Region",
    "RunStatus",
    "SampledAnalysis",
    "Stability",
    "StabilityError",
    "StabilityReport",
    "StallStatus",
    "SyncStatus",
    "analyse",
    "analyse_continuous",
    "analyse_event_based",
    "analyse_sampled",
    "gain_interval",
    "goal_linearisation",
    "is_stable_eigen",
    "is_stable_jury",
    "jury_conditions",
    "kv_min",
    "lyapunov_certificate",
    "payload_start_range",
    "recommend_gains",
    "simulate_synchronised",
    "stall_force_event_based",
    "stall_force_time_based",
]
