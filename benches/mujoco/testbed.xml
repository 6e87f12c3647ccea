<!--
  The single-leg testbed of urdf/testbed.urdf as a MuJoCo model, for the speed comparison of
  issue 7 (benches/mujoco/compare.sh). Same links, masses, inertias, joint axes, origins,
  limits and <dynamics> as the URDF; the fixed-jointed ft_sensor and foot are fused onto the
  lower leg, as the rapier testbed welds them. Scenario values (braked_slope.toml): leg spring
  500 N/m with 2 N·s/m (plus the URDF's 0.5), hip servo 2000 N·m/rad and 20 N·m·s/rad. The
  rail height, gravity tilt, brake and the servo set-points are set by testbed.c each step.
-->
<mujoco model="lptpt_single_leg_testbed">
  <compiler angle="radian" fusestatic="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <worldbody>
    <body name="carriage" pos="0 0 0.42">
      <joint name="rail" type="slide" axis="1 0 0" range="-0.5 0.5" limited="true" frictionloss="0.05"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.0035 0.0013 0.0045"/>
      <body name="hip_link" pos="0 0 -0.02">
        <joint name="hip" type="hinge" axis="0 1 0" range="-0.8 0.8" limited="true" damping="0.01"/>
        <inertial pos="0 0 -0.1" mass="0.15" diaginertia="0.0005 0.0005 0.000005"/>
        <body name="lower_leg" pos="0 0 -0.2">
          <joint name="leg_spring" type="slide" axis="0 0 -1" range="-0.04 0.04" limited="true"
                 stiffness="500" damping="2.5"/>
          <inertial pos="0 0 -0.05" mass="0.03" diaginertia="0.000025 0.000025 0.0000004"/>
          <body name="ft_sensor" pos="0 0 -0.1">
            <inertial pos="0 0 -0.004" mass="0.01" diaginertia="0.0000003 0.0000003 0.0000004"/>
            <body name="foot" pos="0 0 -0.008">
              <inertial pos="0 0 -0.0015" mass="0.005" diaginertia="0.0000001 0.0000001 0.0000001"/>
              <site name="foot_base" pos="0 0 -0.003"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="hip_servo" joint="hip" kp="2000" kv="20" ctrlrange="-0.8 0.8"/>
  </actuator>
</mujoco>
