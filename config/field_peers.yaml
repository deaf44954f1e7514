# Each agent's field_link address (docs/field_link.md). Every agent loads this same file: its
# own entry is where it listens (TCP, and UDP at the same port for heartbeats: open both), the
# others are its peers. Edit to the team's radio addresses.
operator: tcp://192.168.50.10:7400
robot_0: tcp://192.168.50.20:7400
robot_1: tcp://192.168.50.21:7400
