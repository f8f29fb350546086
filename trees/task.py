"""Resolving a task description: possessives replaced by perceptual attributes from what the map knows.

Owns(Michael, Cup) becomes HasLogo(Cup, orbit) when the map says Michael's logo is "orbit" (paper, II).
"""
from __future__ import annotations

from py_trees.common import Status

from executive.contract.results import FailureReason
from knowledge.model import Person
from knowledge.semantic_map import UnknownTermError
from trees import blackboard_keys as keys
from trees.base import ContextLeaf


class ResolveTaskDescription(ContextLeaf):
    """TASK -> DESCRIPTION; fails when the class or the owner is unknown or the owner has no attribute."""

    def __init__(self, name: str = "Resolve task description"):
        super().__init__(name, reads=[keys.TASK], writes=[keys.DESCRIPTION])

    def update(self) -> Status:
        task: keys.Task = self.bb.get(keys.TASK)
        semantic_map = self.context.semantic_map
        if not semantic_map.hierarchy.knows(task.object_class):
            return self.fail(FailureReason.UNKNOWN_CLASS, task.object_class)
        logo = task.logo
        if task.owner is not None:
            try:
                person = semantic_map.entity(task.owner)
            except UnknownTermError as error:
                return self.fail(FailureReason.UNKNOWN_OWNER, str(error))
            if not isinstance(person, Person):
                return self.fail(FailureReason.UNKNOWN_OWNER, f"'{task.owner}' is not a person")
            if person.logo is None and logo is None:
                return self.fail(FailureReason.NO_PERCEPTUAL_ATTRIBUTE, f"the map knows no logo of {task.owner}")
            logo = logo or person.logo
        description = keys.ObjectDescription(task.object_class, logo, task.owner)
        self.bb.set(keys.DESCRIPTION, description)
        source = f"Owns({task.owner}, {task.object_class})" if task.owner else task.object_class
        self.feedback_message = f"{source} -> {description}"
        self.context.events.emit("decision", leaf=self.name, decision="description",
                                 task=source, description=str(description),
                                 object_class=description.object_class, logo=description.logo)
        return Status.SUCCESS
