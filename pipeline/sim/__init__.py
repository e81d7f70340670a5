"""Mission simulation: backward longitudinal simulation with forward elements (seed §3.3).

Modules
-------
``cycle``        distance-based target-speed cycles -> loop arrays (segments, stops, speed drops)
``powertrain``   component models -> loop parameters (:class:`~pipeline.sim.powertrain.SimulationSetup`)
``kernel``       the time-stepping loop (driver, gear shift, engine, powertrain chain), numba-compilable
``components``   components with state in the loop (electrical system): layout and compiled step functions
``component_setup``  components from the vehicle file to the loop's arrays; their summary values and closure
``mission``      one run: loop, fuel/CO2 post-processing, modal frame, summary row, energy balance, checks
``core``         all missions x loadings of a vehicle (the batch of one ``simulate`` job)
``inputs``       reading the vehicle file and the LAB artifacts
``engine_only``  engine-only mode (seed §4.4.1 step 6)
``synthetic``    SYNTHETIC powertrain and cycles for tests and benchmarks
``jit``          optional numba compilation (``NUMBA_DISABLE_JIT=1`` runs the same code as Python)

Modal output (``<mission>.<loading>.modal.parquet``), one row per simulation step; every value is the average
over the step ``[t, t + dt]`` (VMOD.md convention) except ``distance_m`` (end of the step):

``time_s`` (middle of the step), ``dt_s``, ``distance_m``, ``speed_target_kmh`` (cycle target), ``speed_kmh``,
``acceleration_m_per_s2`` (constant in the step), ``gradient_percent``, ``gear`` (0 = neutral, clutch open or
traction interruption), ``engine_speed_rpm``, ``engine_torque_nm`` (torque for the fuel map = output +
auxiliaries + inertia), ``engine_torque_out_nm``, ``engine_torque_full_nm`` (PT1 transient full load),
``engine_torque_drag_nm``, power terms ``p_wheel_kw`` (drivetrain power at the wheels), ``p_air_kw``,
``p_roll_kw``, ``p_grad_kw``, ``p_inertia_kw`` (vehicle + wheels), ``p_brake_kw``, ``p_gbx_loss_kw``,
``p_axle_loss_kw``, ``p_ret_loss_kw``, ``p_clutch_loss_kw``, ``p_aux_kw``, ``p_eng_inertia_kw``,
``p_gbx_inertia_kw``, ``p_fcmap_kw``, ``fuel_map_g_per_h`` (map), ``fuel_g_per_h`` (x WHTC factors),
``driver_action`` (stop, accelerate, cruise, decelerate, brake, coast, overspeed, eco-roll, shift, full-load,
roll), flags ``engine_on``, ``clutch_slip``, ``traction_interruption``, ``flag_full_load``,
``flag_below_motoring``, ``flag_outside_fuel_map``, one ``p_aux_<name>_kw`` per auxiliary and the columns of
the components (electrical system: ``p_<name>_kw`` at the crankshaft, ``p_<name>_alternator_kw``,
``p_<name>_battery_kw``, ``i_<name>_battery_a``, ``p_<name>_battery_loss_kw``, ``soc_percent``,
``p_<name>_unsupplied_kw``, ``p_<name>_curtailed_kw``; ``p_aux_kw`` stays the auxiliaries' power).

See ``docs/simulation.md`` for the method.
"""
