"""The reference controller: an executable model of what the trainer's firmware must do."""
