"""Evidence sentences several effects share (the restoring-force regression, the static test)."""

from __future__ import annotations

import math


def regression(ctx, key) -> list:
    reg = {r["candidate"]: r for r in ctx.diagnostics.get("signature_regression", [])}
    out = []
    if key in reg:
        out.append(f"regressing the declared model's restoring-force residual on its signature explains "
                   f"{reg[key]['held_out_share']:.0%} of it on held-out runs")
    dec = ctx.decision
    if dec is not None and dec.held_out_share is not None:
        out.append(f"fitted to the equation error it removes {dec.held_out_share:.0%} of the held-out residual")
    return out


def simulation(ctx) -> list:
    dec = ctx.decision
    out = []
    if dec is not None and dec.tested:
        out.append(f"in simulation the output error falls from {dec.S_before:.6g} to {dec.S_after:.6g} "
                   f"(threshold {dec.threshold:.4g})")
        if dec.physics:
            out.append(dec.physics)
        if dec.note:
            out.append(dec.note)
    return out


def static_step(ctx, name) -> list:
    st = ctx.static
    if st is None:
        return []
    step = next((s for s in st.steps if s.candidate == name and s.accepted), None)
    if step is None:
        return []
    n = st.force_n.size
    out = [f"the static test's force residual drops from {math.sqrt(step.ssr_before / n):.3g} to "
           f"{math.sqrt(step.ssr_after / n):.3g} N rms with it"]
    if step.note:
        out.append(step.note)
    return out


def stiffness(ctx) -> list:
    return ["the residual is in phase with the relative displacement (an equivalent-stiffness error that "
            "moves the resonance)"] if ctx.decision is not None else []
