//! UR10 kinematics, reachability, trajectory generation and the joint-setpoint stream.
