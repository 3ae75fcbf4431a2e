simloid_add_test(common_test
  SOURCES setup_loader_test.cc json_io_test.cc genome_file_test.cc deploy_setups_test.cc setup_files_test.cc
  LIBS simloid_common)
simloid_add_test(genome_test SOURCES genome/servo_names_test.cc LIBS simloid_genome simloid_robot)
