# One folder per module under test, plus server/ and integration/.
# Guards keep configure working while a folder is still being written.
foreach(dir core metrics nn pose geometry social color face face_gallery face_gallery_matrix store tracking target_id fleet follow following pipeline stream server client console integration load bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
