"""One style for every figure: the outcome palette, model and pair line styles, axis labels."""

from __future__ import annotations

#: One colour per outcome, for every figure (Okabe-Ito, colour-blind safe).
OUTCOME_COLORS = {"FA": "#0072B2", "NC": "#E69F00", "RNC": "#009E73", "FS": "#CC79A7"}


#: How each model is drawn (the paper: current thick, comparison models thin).
MODEL_STYLES = {
    "current": {"color": "black", "linewidth": 2.2, "label": "current model"},
    "no-bridge": {"color": "0.45", "linewidth": 1.0, "label": "without bridge (x_f,2-3 = x_0,2-3)"},
    "drg2002": {"color": "#D55E00", "linewidth": 1.0, "label": "modified DRG (2002)"},
    "kd2006": {"color": "#56B4E9", "linewidth": 1.8, "label": "KD (2006)"},
    "ennis1991": {"color": "#F0E442", "linewidth": 1.0, "label": "Ennis et al. (1991)"},
}


PAIR_STYLES = {"e_w12": "-", "e_w23": "--"}


PAIR_LABELS = {"e_w12": "e_w,1-2", "e_w23": "e_w,2-3"}


#: Colours of the two cases compared in Figures 10-12.
CASE_COLORS = ("black", "#D55E00")


ST_LABEL = "Stokes number St (eq 1, dimensionless)"


EW_LABEL = "wet restitution coefficient e_w (dimensionless)"


FLAGGED_LABEL = "flagged lane (collision cap, solver status, marginal or broken invariant; see the dataset)"
OUTSIDE_VALIDITY_LABEL = "outside the models' validity (Re, Ca, gap/radius or St; see the dataset)"
