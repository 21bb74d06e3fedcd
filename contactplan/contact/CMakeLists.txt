add_library(contactplan_contact contact_set.cc contact_query.cc tangent_basis.cc)
target_link_libraries(contactplan_contact PUBLIC contactplan_model)

if(CONTACTPLAN_BUILD_TESTS)
  add_library(contactplan_contact_test_util STATIC test/test_scene.cc)
  target_link_libraries(contactplan_contact_test_util PUBLIC contactplan_contact GTest::gtest)
  contactplan_add_test(contact_geometry_test SOURCES test/contact_geometry_test.cc
                       LIBS contactplan_contact_test_util)
  contactplan_add_test(contact_jacobian_test SOURCES test/contact_jacobian_test.cc
                       LIBS contactplan_contact_test_util)
  contactplan_add_test(contact_pairs_test SOURCES test/contact_pairs_test.cc
                       LIBS contactplan_contact_test_util)
  contactplan_add_test(tangent_basis_test SOURCES test/tangent_basis_test.cc
                       LIBS contactplan_contact)
  contactplan_add_test(contact_allocation_test SOURCES test/contact_allocation_test.cc
                       LIBS contactplan_contact_test_util contactplan_testing)
endif()
