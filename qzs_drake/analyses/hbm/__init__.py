"""Nonlinear frequency response by harmonic balance (HB): whole branches, stable and unstable.

Layers (each its own module):

* :mod:`.fourier` -- the real Fourier basis of the AFT scheme;
* :mod:`.model` -- what a model provides (forces and partials on sampled states, vectorised;
  internal first-order states);
* :mod:`.network_model` -- the one model of every rig: :class:`~.network_model.NetworkModel` of a
  :class:`~qzs_drake.params.model.RigModel` (any bodies, any elements of ``qzs_drake.elements``,
  internal states, the transmissibility sensors); :mod:`.models` -- :func:`~.models.hb_model`
  (a quarter car hub- or road-driven); :mod:`.duffing` (with closed forms, for tests);
* :mod:`.harmonic_balance` -- residual with AFT, analytic Jacobians (also d/domega), scaling;
* :mod:`.continuation` -- pseudo-arclength with step control through folds;
* :mod:`.floquet` -- multipliers from the monodromy along the HB orbit (vectorised RK4, log-depth product);
* :mod:`.bifurcations` -- detection, classification, location to 1e-4 Hz, branch switching;
* :mod:`.branches` -- :func:`frequency_response`: the period-1 branch and the branches born on it;
* :mod:`.rows` -- sweep rows in the stepped sine's schema, up/down sweeps from branches;
* :mod:`.backbone` -- backbone curves (undamped nonlinear normal modes);
* :mod:`.crosscheck` -- Drake time-domain runs started from HB states;
* :mod:`.sweep` -- :func:`hbm_sweep_rows`, the drop-in for the stepped sine.

Sources: Krack & Gross, *Harmonic Balance for Nonlinear Vibration Problems* (Springer 2019);
Seydel, *Practical Bifurcation and Stability Analysis*; Peletan et al., Nonlinear Dyn 72:671
(2013); Detroux et al., CMAME 296 (2015).  Written from the literature (NLvib is GPL-3.0 and
was not used).
"""
