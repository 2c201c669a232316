# Search space of `rlpipe tune experiment=paper_direct_landing` : what the paper leaves
# open about its direct-landing task (docs/paper_readings.md, rows 1-4, 7-11 and 17), never its
# algorithm ({6,4,6} network, Adadelta, gamma 0.9, delta rewards and the episode stacks stay as
# published). Left out on purpose: the success test's readings (rows 5, 6, 13: heading_test,
# speed_test), because a search over how landings are graded would find the lenient grading,
# not a task the agent solves.
+env.options.start_y: {choices: [[350, 450], [250, 350], [150, 250], [75, 150]]}
+env.options.start_speed: {low: 0.0, high: 30.0}
+env.options.start_tilt: {low: 0.0, high: 11.0}
+env.options.truncated_ends: {choices: [time_limit, none, all]}
+env.options.distance: {choices: [feet, hull]}
+env.options.log_floor: {low: 0.1, high: 10.0, log: true}
+env.options.max_steps: {choices: [200, 600]}
+env.options.fuel_capacity: {choices: [null, 5.0, 10.0, 20.0]}
+env.options.speed_unit: {choices: [px/s, px/frame, px/tick]}
