behavior_name=yo
# yo01.ma: leg 1 of Bornholm Basin section (launch to B1), written by glider-plan from its plan
# planned: descent V_r 0.320 m/s at 23.6 deg, ascent V_r 0.325 m/s at 24.4 deg, 35 dives

<start:b_arg>
b_arg: start_when(enum) 2 # BAW_PITCH_IDLE
b_arg: num_half_cycles_to_do(nodim) 2 # one dive and one climb per surfacing, as planned
# arguments for dive_to
b_arg: d_target_depth(m) 80
b_arg: d_target_altitude(m) 20
b_arg: d_use_bpump(enum) 2 # absolute, cc from neutral
b_arg: d_bpump_value(X) -233.5
b_arg: d_use_pitch(enum) 3 # servo on pitch, rad
b_arg: d_pitch_value(X) -0.3571 # -20.5 deg
b_arg: d_stop_when_hover_for(sec) 180
b_arg: d_stop_when_stalled_for(sec) 240
# arguments for climb_to
b_arg: c_target_depth(m) 3
b_arg: c_target_altitude(m) -1
b_arg: c_use_bpump(enum) 2
b_arg: c_bpump_value(X) 233.6
b_arg: c_use_pitch(enum) 3
b_arg: c_pitch_value(X) 0.3730 # 21.4 deg
b_arg: c_stop_when_hover_for(sec) 180
b_arg: c_stop_when_stalled_for(sec) 240
<end:b_arg>
