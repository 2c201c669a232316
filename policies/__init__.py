"""Trained policies shipped with rlpipe (installed as rlpipe.policies): each folder is a run
folder as `rlpipe train` wrote it, keeping only its delivered checkpoint, with TRAINED.md saying
the command that trained it. Data only: `rlpipe.run.shipped` finds them by name."""
