e2vins_add_gtest(test_dynamicity_weights SOURCES test_dynamicity_weights.cpp LIBS e2vins_estimator)
# Estimator-level: the weight rounds on a synthetic window (uses the estimator tests' sequence).
e2vins_add_gtest(test_weight_rounds SOURCES test_weight_rounds.cpp LIBS e2vins_estimator)
