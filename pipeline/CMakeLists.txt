add_executable(dltsync main.cc)
