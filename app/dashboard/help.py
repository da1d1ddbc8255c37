"""The panel's help text: what each colour and arrow is, and what F_cr and V_cr do."""

HELP_MD = (
    "**Arm**: the robot's own meshes. **Red ball**: the end effector; **blue trail**: its path.  \n"
    "**Orange ball with arrows**: the wrist target — drag an arrow (drag-to-command task). "
    "**Orange trail**: the wrist's path.  \n"
    "**Red arrow**: the interaction force F = k_s (p_wrist − p_ee), length ∝ |F|, labelled with |F|.  \n"
    "**F_cr, V_cr**: above either, the supervisor switches to *command following* (the arm follows the "
    "wrist, qd from eq. 35); below both it returns to *static positioning* (qd held).  \n"
    "**Translucent purple arm**: the ghost (*Ghost controller*), a second controller on the same task.  \n"
    "**Magenta arrow**: a push (**P** or *Push*), or a pull: hold **Ctrl** (⌘) and drag a link.  \n"
    "Keys: **space** play/pause, **r** reset, **→** one step (paused in the history: ← / → step through it), "
    "**H** hides the panels. Plots: solid measured, dashed wanted (qd…) "
    "or the ghost's (g1…)."
)
