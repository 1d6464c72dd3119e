# Finds the Berkeley DB C++ API (Debian: libdb++-dev) and defines BerkeleyDB::CXX.
find_path(BerkeleyDB_INCLUDE_DIR NAMES db_cxx.h)
find_library(BerkeleyDB_CXX_LIBRARY NAMES db_cxx db_cxx-5.3)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(BerkeleyDB REQUIRED_VARS BerkeleyDB_CXX_LIBRARY BerkeleyDB_INCLUDE_DIR)
if(BerkeleyDB_FOUND AND NOT TARGET BerkeleyDB::CXX)
  add_library(BerkeleyDB::CXX UNKNOWN IMPORTED)
  set_target_properties(BerkeleyDB::CXX PROPERTIES
    IMPORTED_LOCATION "${BerkeleyDB_CXX_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${BerkeleyDB_INCLUDE_DIR}")
endif()
mark_as_advanced(BerkeleyDB_INCLUDE_DIR BerkeleyDB_CXX_LIBRARY)
