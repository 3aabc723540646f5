"""What surfaces do with light: materials, PROSPECT-D leaves and the leaf library, greenhouse covers and screens."""
