"""The multiresolutional schema learner and its knowledge base (issue: the learner)."""
