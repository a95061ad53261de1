behavior_name=goto_list
# goto_l03.ma: leg 3 of Norwegian Sea section (M2 to turn), then on to the route's end
# written by glider-plan from its plan

<start:b_arg>
b_arg: num_legs_to_run(nodim) -2 # traverse the list once
b_arg: start_when(enum) 0 # BAW_IMMEDIATELY
b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST
b_arg: list_when_wpt_dist(m) 2400 # arrival radius
b_arg: initial_wpt(enum) 0 # the first waypoint below
b_arg: num_waypoints(nodim) 2
<end:b_arg>
<start:waypoints>
# LONGITUDE LATITUDE
936.0000 7007.2000 # turn
924.0000 7018.0000 # recovery
<end:waypoints>
