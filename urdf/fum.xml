<mujoco model="fum">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0.0 0.0 -9.81"/>
  <worldbody>
    <body name="root">
      <body name="platform" pos="0 0 2.0">
        <joint name="platform_x" type="slide" axis="1 0 0"/>
        <joint name="platform_y" type="slide" axis="0 1 0"/>
        <joint name="platform_z" type="slide" axis="0 0 1"/>
        <joint name="platform_yaw" type="hinge" axis="0 0 1"/>
        <joint name="platform_pitch" type="hinge" axis="0 1 0"/>
        <joint name="platform_roll" type="hinge" axis="1 0 0"/>
        <inertial pos="0.0 0.0 0.7681818181818182" quat="0.7071067811865476 0.0 0.7071067811865475 -0.0" mass="3300.0" diaginertia="3180.0 3812.909090909091 3812.909090909091"/>
        <geom type="cylinder" size="0.5 0.02" rgba="0.55 0.6 0.68 1" contype="0" conaffinity="0"/>
      </body>
      <body name="leg1_cylinder" pos="-1.2898275754155217 0.946754892090723 0.0" quat="0.7506494130536766 -0.20277958875057442 0.16398867450700688 -0.6070532198265269">
        <joint name="leg1_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg1_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160336" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg1_piston" pos="0 0 2.314878297032067">
          <joint name="leg1_slider" type="slide" axis="0 0 1" range="-0.364878297032067 0.5351217029679329"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160336" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg2_cylinder" pos="-1.464827575415522 0.6436460007661695 0.0" quat="-0.15039880329207309 0.04062856368071831 -0.257606612480462 0.9536080709536258">
        <joint name="leg2_u1" type="hinge" axis="1.0 0.0 -2.7755575615628914e-17"/>
        <joint name="leg2_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160336" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg2_piston" pos="0 0 2.314878297032067">
          <joint name="leg2_slider" type="slide" axis="0 0 1" range="-0.364878297032067 0.5351217029679329"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160336" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg3_cylinder" pos="-0.1749999999999999 -1.5904008928568922 0.0" quat="0.9010482163457498 -0.24340815243129277 -0.09361793797345523 0.3465548511270989">
        <joint name="leg3_u1" type="hinge" axis="1.0 0.0 -5.5511151231257815e-17"/>
        <joint name="leg3_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160336" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg3_piston" pos="0 0 2.314878297032067">
          <joint name="leg3_slider" type="slide" axis="0 0 1" range="-0.364878297032067 0.5351217029679329"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160336" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg4_cylinder" pos="0.17499999999999952 -1.5904008928568922 0.0" quat="0.9010482163457498 -0.24340815243129268 0.09361793797345523 -0.34655485112709905">
        <joint name="leg4_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg4_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160336" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg4_piston" pos="0 0 2.314878297032067">
          <joint name="leg4_slider" type="slide" axis="0 0 1" range="-0.364878297032067 0.5351217029679329"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160336" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg5_cylinder" pos="1.464827575415522 0.6436460007661692 0.0" quat="0.1503988032920732 -0.04062856368071833 -0.2576066124804621 0.9536080709536257">
        <joint name="leg5_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg5_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160336" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg5_piston" pos="0 0 2.314878297032067">
          <joint name="leg5_slider" type="slide" axis="0 0 1" range="-0.364878297032067 0.5351217029679329"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160336" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg6_cylinder" pos="1.2898275754155215 0.9467548920907234 0.0" quat="0.7506494130536767 -0.20277958875057425 -0.16398867450700677 0.6070532198265269">
        <joint name="leg6_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg6_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.45" mass="60.0" diaginertia="6.0 6.0 0.15"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.1574391485160334" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg6_piston" pos="0 0 2.3148782970320667">
          <joint name="leg6_slider" type="slide" axis="0 0 1" range="-0.36487829703206653 0.5351217029679334"/>
          <inertial pos="0.0 0.0 -0.55" mass="25.0" diaginertia="3.0 3.0 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.1574391485160334" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg7_cylinder" pos="-0.0 1.45 0.0" quat="0.0 0.0 -0.13378080429607536 0.9910109466609818">
        <joint name="leg7_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg7_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.4" mass="25.0" diaginertia="2.0 2.0 0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.037123425634577" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg7_piston" pos="0 0 2.074246851269154">
          <joint name="leg7_slider" type="slide" axis="0 0 1"/>
          <inertial pos="0.0 0.0 -0.5" mass="8.0" diaginertia="0.8 0.8 0.01"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.037123425634577" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg8_cylinder" pos="-1.255736835487436 -0.7249999999999996 0.0" quat="0.8582406552368754 -0.11585757505911562 0.06689040214803768 -0.495505473330491">
        <joint name="leg8_u1" type="hinge" axis="1.0 0.0 -1.3877787807814457e-17"/>
        <joint name="leg8_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.4" mass="25.0" diaginertia="2.0 2.0 0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.037123425634577" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg8_piston" pos="0 0 2.074246851269154">
          <joint name="leg8_slider" type="slide" axis="0 0 1"/>
          <inertial pos="0.0 0.0 -0.5" mass="8.0" diaginertia="0.8 0.8 0.01"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.037123425634577" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
      <body name="leg9_cylinder" pos="1.2557368354874356 -0.7250000000000006 0.0" quat="0.8582406552368756 -0.11585757505911565 -0.06689040214803764 0.4955054733304906">
        <joint name="leg9_u1" type="hinge" axis="1.0 0.0 0.0"/>
        <joint name="leg9_u2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.0 0.0 0.4" mass="25.0" diaginertia="2.0 2.0 0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 1.037123425634577" size="0.08" contype="0" conaffinity="0"/>
        <body name="leg9_piston" pos="0 0 2.074246851269154">
          <joint name="leg9_slider" type="slide" axis="0 0 1"/>
          <inertial pos="0.0 0.0 -0.5" mass="8.0" diaginertia="0.8 0.8 0.01"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1.037123425634577" size="0.04" contype="0" conaffinity="0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="leg1_spherical" body1="leg1_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg2_spherical" body1="leg2_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg3_spherical" body1="leg3_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg4_spherical" body1="leg4_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg5_spherical" body1="leg5_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg6_spherical" body1="leg6_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg7_spherical" body1="leg7_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg8_spherical" body1="leg8_piston" body2="platform" anchor="0 0 0"/>
    <connect name="leg9_spherical" body1="leg9_piston" body2="platform" anchor="0 0 0"/>
  </equality>
</mujoco>
