"""Running a course: the student release, the Gradescope autograder, grading a whole class.

release.py        `atmos release`: the repository students get (no solutions, public tests only)
gradescope.py     `atmos gradescope`: the autograder archive, and what runs in its container
submission_upload.py  a submission as uploaded (files, a folder, a .zip) made into a folder
class_grading.py  `atmos grade-class`: every submission of a class, reports and a class CSV
summary.py        the staff's summary: score distributions and the most common failing tests
throughput.py     `atmos bench-class`: submissions graded per minute, to size a machine
"""
