palletdock_add_test(localizer_test localizer_test.cc acceptance_check_test.cc deviation_estimator_test.cc
                    genetic_search_test.cc nelder_mead_test.cc search_region_test.cc
                    localizer_options_validation_test.cc localize_request_test.cc
                    pose_refinement_test.cc candidate_evaluation_test.cc energy_function_test.cc)
palletdock_add_test(localizer_accuracy_test localizer_accuracy_test.cc)
palletdock_add_test(localizer_cancellation_test localizer_cancellation_test.cc)
palletdock_add_test(distance_field_cache_test distance_field_cache_test.cc)
palletdock_add_test(entry_face_accuracy_test entry_face_accuracy_test.cc)
