"""socialdm's trial server: FastAPI app, SQL store, learner service, export."""
