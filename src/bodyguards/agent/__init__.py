"""What every agent layer speaks: plans, views, knowledge, mission parameters, the radio condition."""
