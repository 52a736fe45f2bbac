mhg_library(synth
  SOURCES src/analytic_motion.cpp src/builder.cpp src/scenes.cpp
  DEPS mhg::hierarchy mhg::scene mhg::bundle)
