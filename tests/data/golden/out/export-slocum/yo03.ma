behavior_name=yo
# yo03.ma: leg 3 of Norwegian Sea section (M2 to turn), written by glider-plan from its plan
# planned: descent V_r 0.184 m/s at 19.5 deg, ascent V_r 0.181 m/s at 17.6 deg, 5 dives

<start:b_arg>
b_arg: start_when(enum) 2 # BAW_PITCH_IDLE
b_arg: num_half_cycles_to_do(nodim) 2 # one dive and one climb per surfacing, as planned
# arguments for dive_to
b_arg: d_target_depth(m) 521
b_arg: d_target_altitude(m) 20
b_arg: d_use_bpump(enum) 2 # absolute, cc from neutral
b_arg: d_bpump_value(X) -76.2
b_arg: d_use_pitch(enum) 3 # servo on pitch, rad
b_arg: d_pitch_value(X) -0.2840 # -16.3 deg
b_arg: d_stop_when_hover_for(sec) 180
b_arg: d_stop_when_stalled_for(sec) 240
# arguments for climb_to
b_arg: c_target_depth(m) 3
b_arg: c_target_altitude(m) -1
b_arg: c_use_bpump(enum) 2
b_arg: c_bpump_value(X) 78.6
b_arg: c_use_pitch(enum) 3
b_arg: c_pitch_value(X) 0.2445 # 14.0 deg
b_arg: c_stop_when_hover_for(sec) 180
b_arg: c_stop_when_stalled_for(sec) 240
<end:b_arg>
