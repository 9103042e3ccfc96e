"""Plant simulation: closed-chain rigid-body dynamics plus actuator and sensor models."""
