"""Gymnasium environments of robota-teach (the ``gym`` extra: ``pip install 'robota-teach[gym]'``).

Importing this module registers:

- ``RobotaTeach/Khepera-v0``: the Khepera in evaluation trials (``KheperaEnv``);
- ``RobotaTeach/Robota-v0``: the Robota doll taught by an agent playing its demonstrator
  (``RobotaEnv``).

``HierarchyPolicy`` runs a session's learned hierarchy as a policy and ``rollout`` runs one
episode with it; a rollout equals ``evaluate``'s trial of the same seed and index. See
docs/gym.md.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError:
    raise ImportError("robota_teach.gym needs gymnasium: pip install 'robota-teach[gym]'"
                      ) from None

from robota_teach.gym.khepera import KheperaEnv
from robota_teach.gym.policy import HierarchyPolicy, Rollout, rollout
from robota_teach.gym.robota import RobotaEnv

KHEPERA_ID = "RobotaTeach/Khepera-v0"
ROBOTA_ID = "RobotaTeach/Robota-v0"

for _id, _entry in ((KHEPERA_ID, "robota_teach.gym.khepera:KheperaEnv"),
                    (ROBOTA_ID, "robota_teach.gym.robota:RobotaEnv")):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry)

__all__ = ["KHEPERA_ID", "ROBOTA_ID", "HierarchyPolicy", "KheperaEnv", "RobotaEnv", "Rollout",
           "rollout"]
