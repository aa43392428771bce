"""Error coordinates for the traced loop (drake_flex.compiled.tracing).

A state entry x_k that tracks an entry y of its system's input (declared
by the system's ``tracking_states``: the differentiating filter's y_hat
tracks y) is integrated as the error

    e_k = y(x) - x_k,      e_k' = sum_j (dy/dx_j) f_j + dy/dt - f_k

instead of x_k itself. The filter's acceleration estimate (thesis eq.
3.24), (y - y_hat - 2 mu d y_hat') / mu^2, reads the difference of two
states of order one. Stored apart, each carries a rounding of about eps
|y|, which the division by mu^2 and the law's gain K1 / mu^2 amplify: at
K1 = 1e4 one rounding step of a joint angle moves the law's v'' by 4.4
(docs/performance.md), and an error-controlled integrator's steps then
follow the rounding instead of the dynamics. Stored as e_k, the
difference carries a rounding of eps |e_k| only, and Drake's symbolic
sums cancel y - (y - e_k) to e_k exactly, so the traced expressions read
e_k itself. The loop is the same ODE in other coordinates.

A pair stays in value coordinates where y is not differentiable (an
if-then-else, an absolute value), reads a shared value of the trace, or
reads another tracked entry.
"""

from __future__ import annotations

from pydrake.symbolic import Expression, ExpressionKind, Variable


def tracked(sym_diagram, x: list[Variable], t: Variable) -> dict:
    """k -> y_k for every entry k of the state ``x`` of the symbolic
    diagram that tracks an input expression y_k (of x and t)."""
    # a context of its own: the trace's caches its ports' values with the
    # shared variables w in them, and y_k must be of x and t alone
    context = sym_diagram.CreateDefaultContext()
    context.SetTime(Expression(t))
    context.SetContinuousState([Expression(v) for v in x])
    index = {v.get_id(): k for k, v in enumerate(x)}
    out = {}
    for system in sym_diagram.GetSystems():
        pairs = getattr(system, "tracking_states", None)
        if pairs is None:
            continue
        sub = system.GetMyContextFromRoot(context)
        state = sub.get_continuous_state_vector().CopyToVector()
        for i, port, j in pairs():
            if not (0 <= i < state.size and 0 <= port <
                    system.num_input_ports() and 0 <= j <
                    system.get_input_port(port).size()):
                raise ValueError(
                    f"{system.get_name()}.tracking_states() names (state "
                    f"{i}, input port {port}, entry {j}); it has "
                    f"{state.size} continuous states and "
                    f"{system.num_input_ports()} input ports")
            (variable,) = state[i].GetVariables()
            y = system.get_input_port(port).Eval(sub)[j]
            out[index[variable.get_id()]] = _expression(y)
    return out


def rate(y: Expression, x: list[Variable], f: list[Expression],
         t: Variable) -> Expression:
    """dy/dt along x' = f: sum_j (dy/dx_j) f_j + the explicit dy/dt.
    Raises RuntimeError where y is not differentiable."""
    index = {v.get_id(): j for j, v in enumerate(x)}
    out = Expression(0.0)
    for v in y.GetVariables():
        dy = y.Differentiate(v)
        if not _smooth(dy):  # piecewise (a min, max or abs: NaN at kinks)
            raise RuntimeError(f"{y} is not differentiable everywhere")
        out += dy if v.get_id() == t.get_id() else dy * f[index[v.get_id()]]
    return out


def transform(t: Variable, x: list[Variable], f: list[Expression],
              levels: list, signals: dict, tracks: dict):
    """(x, f, levels, signals, errors) in error coordinates for the
    entries of ``tracks`` (k -> y_k, ``tracked``) that qualify (module
    doc); errors is k -> y_k for those, empty when none does."""
    allowed = {v.get_id() for v in x} | {t.get_id()}
    candidates = {k: y for k, y in tracks.items()
                  if {v.get_id() for v in y.GetVariables()} <= allowed}
    replaced = {x[k].get_id() for k in candidates}
    errors, rates = {}, {}
    for k, y in candidates.items():
        if {v.get_id() for v in y.GetVariables()} & replaced:
            continue
        try:
            rates[k] = rate(y, x, f, t)
        except RuntimeError:  # not differentiable
            continue
        errors[k] = y
    if not errors:
        return x, f, levels, signals, {}
    x = list(x)
    substitution = {}
    for k, y in errors.items():
        e = Variable(f"e{k}")
        substitution[x[k]] = y - e
        x[k] = e

    def sub(values):
        return [_expression(v).Substitute(substitution) for v in values]

    f = sub([rates[k] - fk if k in errors else fk
             for k, fk in enumerate(f)])
    levels = [(names, sub(exprs)) for names, exprs in levels]
    signals = {name: sub(v) for name, v in signals.items()}
    return x, f, levels, signals, errors


def _expression(value) -> Expression:
    return value if isinstance(value, Expression) else Expression(value)


def _smooth(e: Expression) -> bool:
    """Whether ``e`` has no if-then-else and no NaN."""
    kind = e.get_kind()
    if kind in (ExpressionKind.IfThenElse, ExpressionKind.NaN):
        return False
    if kind in (ExpressionKind.Constant, ExpressionKind.Var):
        return True
    _, args = e.Unapply()
    return all(_smooth(a) for a in args if isinstance(a, Expression))
