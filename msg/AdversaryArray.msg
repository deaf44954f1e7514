# The adversaries an agent knows of.
Header header
bodyguards/Adversary[] adversaries
