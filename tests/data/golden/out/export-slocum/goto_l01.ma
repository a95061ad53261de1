behavior_name=goto_list
# goto_l01.ma: leg 1 of Bornholm Basin section (launch to B1), then on to the route's end
# written by glider-plan from its plan

<start:b_arg>
b_arg: num_legs_to_run(nodim) -2 # traverse the list once
b_arg: start_when(enum) 0 # BAW_IMMEDIATELY
b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST
b_arg: list_when_wpt_dist(m) 500 # arrival radius
b_arg: initial_wpt(enum) 0 # the first waypoint below
b_arg: num_waypoints(nodim) 3
<end:b_arg>
<start:waypoints>
# LONGITUDE LATITUDE
1545.0000 5518.0000 # B1
1554.0000 5512.0000 # B2
1542.0000 5509.0000 # recovery
<end:waypoints>
