"""Case -> runtime objects: the one place where descriptive names meet kernel symbols."""
