"""uqrotor subpackage."""
