gd_add_module(render DEPS gd_assets PRIVATE_DEPS OpenGL::EGL embree fmt::fmt opencv::imgcodecs opencv::imgproc opencv::core)
