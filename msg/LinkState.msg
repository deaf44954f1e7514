# Whether two agents can communicate now (eq:com).
Header header
string a
string b
bool connected          # eq:com holds
float64 distance        # [m] between them (NaN if unknown)
bool line_of_sight      # in simulation: no obstacle between them on the ground truth
float64 quality         # on hardware: the link-quality reading compared with the threshold
string reason           # why not connected, or why a packet was not delivered ("" when it was)
