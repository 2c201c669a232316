"""Pictures of the MuJoCo walker's estimated 16-state model, drawn as the lecture's 4 x 4 grid of
leg states (rows: the left leg's position, columns: the right leg's; ``plots_finite.draw_walker``
draws the values and the gait on the same grid): per action, the reward R(s, a) the physics
paid, where the legs went, how often the walker fell, and what the cartoon pays instead.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import FancyArrowPatch, Rectangle

from rlpipe.envs import CartoonWalker, FiniteMDP
from rlpipe.envs.cartoon_walker import BAD_STATES
from rlpipe.envs.walker.abstraction import FALLEN, NUM_STATES

from .plots_finite import CMAP

POSITIONS = ("back, down", "back, up", "fwd, up", "fwd, down")
"""A leg's four positions, the lecture's numbering (envs/cartoon_walker.py)."""
REWARD_RANGE = 10.0
"""The colour scale: the cartoon's rewards are -10, 0 and +10."""


def draw_model_action(ax: Axes, mdp: FiniteMDP, action: int) -> None:
    """Action ``action`` of an estimated walker model: each state coloured by R(s, a) (printed,
    the cartoon's reward in brackets), an arrow to its most likely next leg state, the share of
    falls; the states with both legs up (never tried: the walker falls into them) hatched."""
    rewards = mdp.expected_reward[:NUM_STATES, action]
    cartoon = CartoonWalker().expected_reward[:, action]
    ax.imshow(rewards.reshape(4, 4), cmap=CMAP, vmin=-REWARD_RANGE, vmax=REWARD_RANGE)
    for s in range(NUM_STATES):
        r, c = divmod(s, 4)
        ax.text(c - 0.42, r - 0.32, str(s), fontsize=7, color="w", ha="left", va="center")
        if s in BAD_STATES:
            ax.add_patch(
                Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, hatch="//", edgecolor="grey")
            )
            continue
        ax.text(c, r, f"{rewards[s]:+.1f} ({cartoon[s]:+.0f})", fontsize=6, color="w",
                ha="center", va="center")  # fmt: skip
        fall = mdp.P[s, action, FALLEN]
        if fall >= 0.005:
            ax.text(c, r + 0.3, f"falls {fall:.0%}", fontsize=6, color="w", ha="center")
        if fall < 1.0:
            following = int(np.argmax(mdp.P[s, action, :NUM_STATES]))
            rn, cn = divmod(following, 4)
            ax.add_patch(
                FancyArrowPatch(
                    (c, r + 0.12),
                    (cn, rn + 0.12),
                    arrowstyle="-|>",
                    mutation_scale=8,
                    color="white",
                    lw=0.8,
                    shrinkA=9,
                    shrinkB=9,
                    connectionstyle="arc3,rad=0.25",
                )
            )
    ax.set_xticks(range(4), POSITIONS, fontsize=6)
    ax.set_yticks(range(4), POSITIONS, fontsize=6)
    ax.set_xlabel("right leg", fontsize=7)
    ax.set_ylabel("left leg", fontsize=7)
    ax.set_title(f"action {action}: {mdp.action_labels[action]}", fontsize=9)


def draw_model(axes, mdp: FiniteMDP) -> None:
    """The four actions of an estimated walker model, one grid each (``axes``: four Axes)."""
    for action, ax in enumerate(np.ravel(axes)):
        draw_model_action(ax, mdp, action)
    figure = np.ravel(axes)[0].figure
    mappable = np.ravel(axes)[0].images[0]
    figure.colorbar(mappable, ax=list(np.ravel(axes)), shrink=0.6, label="R(s, a) estimated")
