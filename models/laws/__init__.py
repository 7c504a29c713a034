"""The adhesion laws μ(s, w), one module each: ``eq4`` (the paper's Eq. 4 with Table 1) and ``polach``
(Polach's creep-force law). Each owns its formulas, derivatives, symbolic form for Exudyn, config keys,
named sets and checks (``base.AdhesionLaw``); the registry that lists them is ``models.adhesion``."""
