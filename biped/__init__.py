"""The Unitree G1 on PCFS feet: models, sensing, estimation, balance, episodes, CLI.

Modules (imported on demand; each pulls in MuJoCo and/or placo):

* :mod:`biped.g1` — the URDF with PCFS toes and placo's frames;
* :mod:`biped.model` — the MuJoCo robot and scenes; :mod:`biped.terrain` — terrains;
* :mod:`biped.kinematics` — the placo view; :mod:`biped.robot` — the G1's description
  for the walking controller (its whole-body IK: :mod:`walking.wbc`);
* :mod:`biped.sensing` — the sensing boundary; :mod:`biped.estimation` — the estimator;
* :mod:`biped.balance` — standing balance; :mod:`biped.sim`, :mod:`biped.truth`,
  :mod:`biped.episodes` — the simulation loop, ground truth and episodes;
* :mod:`biped.campaign` — stress campaigns; :mod:`biped.provenance` — the versions a
  result was computed with;
* :mod:`biped.cli` — the ``biped`` command line.
"""
