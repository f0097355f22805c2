# One opponent robot as the world model sees it, in the field frame (see WorldModel.msg).

uint8 ROLE_UNKNOWN = 0
uint8 ROLE_GOALKEEPER = 1
uint8 ROLE_FIELD_PLAYER = 2

uint8 id          # the source's track id of this opponent; stable while it stays seen
uint8 role        # one of ROLE_*; ROLE_UNKNOWN when the source cannot tell
float64 x         # position, metres, field frame
float64 y         # position, metres, field frame
float64 theta     # heading, radians in (-pi, pi], counter-clockwise from +x, as the source estimates it
float64 vx        # velocity, metres per second, field frame
float64 vy        # velocity, metres per second, field frame
