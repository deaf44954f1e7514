# The comm relay's running totals of delivery attempts since it started (latched, republished
# after every attempt): a subscriber that missed messages, or joined late, still has them all.
# The stamp is the time of the last attempt counted.
Header header
uint32 delivered   # attempts that reached the receiver's inbox
uint32 dropped     # attempts that did not (out of range or sight, failed, lost, no transform)
uint32 lost        # of those dropped, the ones the radio's packet loss lost ("lost ..." reasons)
uint32 malformed   # packets rejected before routing (mismatched sizes, NaN, too large, future stamps)
