gd_add_module(retarget DEPS gd_assets PRIVATE_DEPS NLopt::nlopt fcl embree fmt::fmt)
