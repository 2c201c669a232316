"""Pictures of the finite worlds: Q-tables as heatmaps, and values with the greedy policy drawn on
the world itself (arrows on the grid, the rover's line, the walker's gait cycle).

Every function draws into a Matplotlib ``Axes`` from a world (``rlpipe.envs.FiniteMDP``) and its
tables, whoever computed them: a run's summary.json, or ``rlpipe.tabular`` in a notebook.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import FancyArrowPatch, Rectangle

from rlpipe.envs import CartoonWalker, FiniteMDP, GridWorld, MarsRover
from rlpipe.envs.cartoon_walker import BAD_STATES, STROKE_REWARD

GRID_ARROWS = {0: (0.0, -0.32), 1: (0.32, 0.0), 2: (0.0, 0.32), 3: (-0.32, 0.0)}
"""Grid-world action -> arrow (dx, dy) in image coordinates (rows grow downwards)."""
TIE_TOLERANCE = 1e-9
"""Actions within this of the best Q are all drawn (Sutton and Barto draw every tied arrow)."""
CMAP = "viridis"


def as_q_array(Q: Sequence[Sequence[float | None]]) -> np.ndarray:
    """A Q-table from summary.json (None for a masked action) as floats with -inf."""
    return np.array([[-np.inf if q is None else q for q in row] for row in Q], dtype=float)


def best_actions(Q: np.ndarray) -> list[np.ndarray]:
    """Per state, every action whose Q is within TIE_TOLERANCE of the best."""
    best = Q.max(axis=1, keepdims=True)
    return [np.flatnonzero(row >= b - TIE_TOLERANCE) for row, b in zip(Q, best)]


def draw_q_table(ax: Axes, mdp: FiniteMDP, Q: np.ndarray, title: str = "Q(s, a)") -> None:
    """The Q-table as a heatmap, actions as rows and states as columns (the lecture's layout),
    each cell printed; masked actions grey; the greedy action of each state outlined."""
    Q = np.asarray(Q, dtype=float)
    shown = np.ma.masked_invalid(np.where(np.isfinite(Q), Q, np.nan)).T
    image = ax.imshow(shown, cmap=CMAP, aspect="auto")
    ax.figure.colorbar(image, ax=ax, shrink=0.8)
    finite = Q[np.isfinite(Q)]
    middle = (finite.min() + finite.max()) / 2 if finite.size else 0.0
    for s in range(Q.shape[0]):
        for a in range(Q.shape[1]):
            q = Q[s, a]
            text = "-" if not np.isfinite(q) else f"{q:.3g}"
            color = "black" if np.isfinite(q) and q > middle else "white"
            ax.text(s, a, text, ha="center", va="center", fontsize=7, color=color)
    for s, actions in enumerate(best_actions(np.where(np.isfinite(Q), Q, -np.inf))):
        for a in actions:
            ax.add_patch(Rectangle((s - 0.5, a - 0.5), 1, 1, fill=False, edgecolor="red", lw=1.5))
    ax.set_xticks(range(Q.shape[0]), mdp.state_labels, fontsize=7)
    ax.set_yticks(range(Q.shape[1]), mdp.action_labels, fontsize=7)
    ax.set_xlabel("state")
    ax.set_title(title + " (red: greedy)")


def draw_policy(
    ax: Axes,
    mdp: FiniteMDP,
    V: np.ndarray,
    Q: np.ndarray | None = None,
    policy: Sequence[int] | None = None,
) -> None:
    """The values and the greedy policy on the world's own picture (dispatch by world)."""
    V = np.asarray(V, dtype=float)
    actions = best_actions(np.asarray(Q, float)) if Q is not None else [[a] for a in policy]
    if isinstance(mdp, GridWorld):
        draw_grid(ax, mdp, V, actions)
    elif isinstance(mdp, MarsRover):
        draw_rover(ax, mdp, V, [a[0] for a in actions])
    elif isinstance(mdp, CartoonWalker):
        draw_walker(ax, mdp, V, np.array([a[0] for a in actions]))
    else:
        ax.bar(range(mdp.n_states), V)
        ax.set_xticks(range(mdp.n_states), mdp.state_labels)
        ax.set_title("V(s)")


def draw_grid(ax: Axes, mdp: GridWorld, V: np.ndarray, actions: Sequence[Sequence[int]]) -> None:
    """V on the grid with an arrow for every greedy action (ties all drawn), goals marked."""
    rows, cols = mdp.grid_shape
    image = ax.imshow(V.reshape(rows, cols), cmap=CMAP)
    ax.figure.colorbar(image, ax=ax, shrink=0.8)
    for s in range(mdp.n_states):
        r, c = divmod(s, cols)
        if mdp.terminal[s]:
            ax.text(c, r, f"goal\n{V[s]:.3g}", ha="center", va="center", fontsize=8, color="w")
            continue
        ax.text(c, r + 0.3, f"{V[s]:.3g}", ha="center", va="center", fontsize=7, color="w")
        for a in actions[s]:
            dx, dy = GRID_ARROWS[int(a)]
            ax.annotate(
                "",
                xy=(c + dx, r - 0.08 + dy),
                xytext=(c, r - 0.08),
                arrowprops={"arrowstyle": "->", "color": "white", "lw": 1.2},
            )
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title("V(s) and the greedy policy")


def draw_rover(ax: Axes, mdp: MarsRover, V: np.ndarray, policy: Sequence[int]) -> None:
    """The rover's line of states: R(s) below, V(s) inside, the greedy move as an arrow."""
    rewards = mdp.expected_reward[:, 0]
    n = mdp.n_states
    image = ax.imshow(V[None, :], cmap=CMAP, extent=(-0.5, n - 0.5, 0.5, -0.5))
    ax.figure.colorbar(image, ax=ax, shrink=0.9, aspect=10)
    for s in range(n):
        ax.text(s, -0.2, f"V={V[s]:.3g}", ha="center", va="center", fontsize=8, color="w")
        ax.text(s, 0.75, f"R={rewards[s]:.3g}", ha="center", va="center", fontsize=8)
        if mdp.terminal[s]:
            ax.text(s, 0.15, "end", ha="center", va="center", fontsize=8, color="w")
            continue
        step = -0.35 if mdp.action_labels[policy[s]] == "left" else 0.35
        ax.annotate(
            "",
            xy=(s + step, 0.15),
            xytext=(s - step / 3, 0.15),
            arrowprops={"arrowstyle": "->", "color": "white", "lw": 1.5},
        )
    ax.set_xticks(range(n), [f"state {label}" for label in mdp.state_labels], fontsize=8)
    ax.set_yticks([])
    ax.set_ylim(1.0, -0.5)
    ax.set_title("V(s) and the greedy move")


def greedy_path(
    mdp: FiniteMDP, policy: Sequence[int], start: int | None = None
) -> tuple[list[int], list[int]]:
    """States visited by the greedy policy from ``start`` (the world's start state by default),
    following each action's most likely successor: (the way in, the cycle it settles into)."""
    state = int(np.argmax(mdp.start)) if start is None else int(start)
    seen: list[int] = []
    while state not in seen and not mdp.terminal[state]:
        seen.append(state)
        state = int(np.argmax(mdp.P[state, int(policy[state])]))
    if mdp.terminal[state]:
        return [*seen, state], []
    first = seen.index(state)
    return seen[:first], seen[first:]


def draw_walker(ax: Axes, mdp: FiniteMDP, V: np.ndarray, policy: Sequence[int]) -> None:
    """The walker's 16 states (rows: left leg position, columns: right leg) coloured by V, the
    falling states (both legs up) hatched, and the gait: the cycle the greedy policy walks from
    the start (dashed: the way into it; red: a stroke, a move paid at least half the cartoon's
    stroke). ``mdp``: the Cartoon Walker, or the MuJoCo walker's estimated model (its 17th
    state, fallen, is not drawn)."""
    V = np.asarray(V, dtype=float)[:16]
    image = ax.imshow(V.reshape(4, 4), cmap=CMAP)
    ax.figure.colorbar(image, ax=ax, shrink=0.8)
    rewards = mdp.expected_reward
    for s in range(16):
        r, c = divmod(s, 4)
        ax.text(c - 0.38, r - 0.3, str(s), fontsize=7, color="w", ha="left", va="center")
        ax.text(c, r + 0.32, f"{V[s]:.3g}", fontsize=6, color="w", ha="center", va="center")
        if s in BAD_STATES:
            ax.add_patch(
                Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, hatch="//", edgecolor="grey")
            )
    way_in, cycle = greedy_path(mdp, policy)
    path = [*way_in, *cycle, *cycle[:1]]
    for k, (a, b) in enumerate(zip(path, path[1:])):
        (ra, ca), (rb, cb) = divmod(a, 4), divmod(b, 4)
        stroke = rewards[a, policy[a]] >= STROKE_REWARD / 2
        ax.add_patch(
            FancyArrowPatch(
                (ca, ra),
                (cb, rb),
                arrowstyle="-|>",
                mutation_scale=12,
                color="red" if stroke else "white",
                lw=1.6,
                linestyle="--" if k < len(way_in) else "-",
                connectionstyle="arc3,rad=0.15",
            )
        )
    positions = ["back, down", "back, up", "fwd, up", "fwd, down"]
    ax.set_xticks(range(4), positions, fontsize=7)
    ax.set_yticks(range(4), positions, fontsize=7)
    ax.set_xlabel("right leg")
    ax.set_ylabel("left leg")
    gait = " ".join(str(s) for s in cycle)
    ax.set_title(f"gait {gait} (red: a forward stroke)", fontsize=9)


def draw_parameter_sweep(
    ax_values: Axes,
    ax_policy: Axes,
    mdp: FiniteMDP,
    xs: Sequence[float],
    values: Sequence[np.ndarray],
    policies: Sequence[np.ndarray],
    xlabel: str,
) -> None:
    """How the optimal values (left) and greedy actions (right) of the non-terminal states move
    with a parameter: ``values`` and ``policies`` are [len(xs), S], one row per value of x."""
    values, policies = np.asarray(values), np.asarray(policies)
    states = np.flatnonzero(~mdp.terminal)
    for s in states:
        ax_values.plot(xs, values[:, s], marker="o", label=f"state {mdp.state_labels[s]}")
    ax_values.set_xlabel(xlabel)
    ax_values.set_ylabel("V*(s)")
    ax_values.legend(fontsize="small")
    ax_values.grid(alpha=0.3)
    shown = policies[:, states].T
    ax_policy.imshow(shown, cmap="coolwarm", aspect="auto", vmin=0, vmax=mdp.n_actions - 1)
    for i in range(len(xs)):
        for row, s in enumerate(states):
            label = mdp.action_labels[policies[i, s]]
            ax_policy.text(i, row, label, ha="center", va="center", fontsize=8)
    ax_policy.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
    ax_policy.set_yticks(range(len(states)), [f"state {mdp.state_labels[s]}" for s in states])
    ax_policy.set_xlabel(xlabel)
    ax_policy.set_title("greedy action")
