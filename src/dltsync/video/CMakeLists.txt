find_package(PkgConfig REQUIRED)
    pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
        add_library(dltsync_video video_writer.cc video_reader.cc)
            target_link_libraries(dltsync_video PUBLIC dltsync_core PRIVATE PkgConfig::LIBAV)
