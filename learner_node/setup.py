"""Packaging of learner_node (ament_python): colcon builds it into lib/learner_node/."""

from setuptools import find_packages, setup

PACKAGE = 'learner_node'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='Hierarchical learner: tile coding, Sarsa(lambda) skills, SMDP Q(lambda).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'learner_node = learner_node.node:main',
            'train = learner_node.trainer:main',
            'bench = learner_node.bench:main',
            'experiment = learner_node.experiments.cli:main',
            'claims = learner_node.experiments.report:main',
        ],
    },
)
